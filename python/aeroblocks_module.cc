// The Python module `aeroblocks` (compiled part, `aeroblocks._aeroblocks`): a thin layer over
// the public runtime and analysis API. Diagrams are loaded, given overrides (the command
// line's --set), validated and run here; results come back as numpy arrays with their column
// names and units; linearization and flutter as arrays. InputError and RunError become the
// Python exceptions aeroblocks.InputError (a ValueError) and aeroblocks.RunError (a
// RuntimeError) with the same messages as the command line prints.
#include <pybind11/complex.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "analysis/diagram_source.h"
#include "analysis/flutter.h"
#include "analysis/linearize.h"
#ifdef AEROBLOCKS_HAVE_HDF5
#include "results/hdf5_results.h"
#endif
#include "runtime/core/errors.h"
#include "runtime/core/registry.h"
#include "runtime/graph/compiler.h"
#include "runtime/graph/diagram_spec.h"
#include "runtime/sim/simulator.h"

namespace py = pybind11;
using namespace aeroblocks;

namespace {

using ojson = nlohmann::ordered_json;

// A diagram document and the overrides set on it from Python (applied at every compile, as
// --set does, so the file itself is never changed).
class PyDiagram {
 public:
  PyDiagram(ojson document, std::string file) : document_(std::move(document)), file_(std::move(file)) {}

  static PyDiagram load(const std::string& path) { return PyDiagram(read_json_file(path), path); }
  static PyDiagram from_json(const std::string& text, const std::string& file) {
    try {
      return PyDiagram(ojson::parse(text), file);
    } catch (const nlohmann::json::parse_error& e) {
      throw InputError(ErrorLocation{file, "", ""}, std::string("invalid JSON: ") + e.what());
    }
  }

  // NAME (a diagram parameter), BLOCK.PARAM, time.stop, solver.rtol ...: a number, a list
  // (as JSON) or a string (an expression or a plain string). Replaces an earlier value.
  void set(const std::string& name, const py::handle& value) {
    set_many({{name, py::reinterpret_borrow<py::object>(value)}});
  }
  // Several at once, validated together (solver.method=rk4 needs solver.step with it).
  void set_many(const std::vector<std::pair<std::string, py::object>>& values) {
    std::vector<Override> trial = overrides_;
    for (const auto& [name, value] : values) replace(trial, {name, override_text(value)});
    // Validate now, so that a bad name or value is reported where it is set.
    parse_diagram(document_, file_, trial);
    overrides_ = std::move(trial);
  }
  static std::string override_text(const py::handle& value) {
    std::string text;
    if (py::isinstance<py::bool_>(value)) text = value.cast<bool>() ? "true" : "false";
    else if (py::isinstance<py::int_>(value) || py::isinstance<py::float_>(value))
      text = analysis::override_number(value.cast<double>());
    else if (py::isinstance<py::str>(value)) text = value.cast<std::string>();
    else text = py::module_::import("json").attr("dumps")(value).cast<std::string>();
    return text;
  }
  void unset(const std::string& name) {
    std::erase_if(overrides_, [&](const Override& o) { return o.name == name; });
  }
  std::map<std::string, std::string> overrides() const {
    std::map<std::string, std::string> m;
    for (const auto& o : overrides_) m[o.name] = o.value;
    return m;
  }
  // The diagram parameters after the overrides (the mask of the top level).
  std::map<std::string, double> parameters() const { return spec().parameters.variables(); }
  std::string name() const { return spec().name; }
  const std::string& file() const { return file_; }
  std::string json_text() const { return document_.dump(2); }

  DiagramSpec spec(const std::vector<Override>& extra = {}) const {
    std::vector<Override> all = overrides_;
    for (const auto& o : extra) replace(all, o);
    return parse_diagram(document_, file_, all);
  }
  std::unique_ptr<CompiledDiagram> compile(const std::vector<Override>& extra = {}) const {
    return compile_diagram(spec(extra));
  }
  std::vector<Override> with(const py::dict& extra) const {
    std::vector<Override> out;
    PyDiagram copy = *this;
    std::vector<std::pair<std::string, py::object>> values;
    for (const auto& [k, v] : extra) values.emplace_back(k.cast<std::string>(), py::reinterpret_borrow<py::object>(v));
    copy.set_many(values);
    for (const auto& o : copy.overrides_) out.push_back(o);
    return out;
  }
  const ojson& document() const { return document_; }

 private:
  static void replace(std::vector<Override>& list, const Override& o) {
    for (auto& x : list)
      if (x.name == o.name) {
        x.value = o.value;
        return;
      }
    list.push_back(o);
  }
  ojson document_;
  std::string file_;
  std::vector<Override> overrides_;
};

// One run's records: columns (t first), a rows x columns array, units per column.
struct PyResult {
  std::vector<std::string> columns;
  std::vector<std::string> units;
  py::array_t<double> data;
  SimulationStats stats;
};

// Units per recorded column, from the output port behind it ("" where none is declared).
std::vector<std::string> column_units(const CompiledDiagram& d) {
  std::vector<std::string> units = {"s"};
  for (const auto& r : d.records) {
    for (int j = 0; j < r.width; ++j) {
      const int signal = r.signal + j;
      std::string unit;
      for (const auto& b : d.blocks) {
        for (std::size_t o = 0; o < b.output_signal.size(); ++o) {
          if (signal < b.output_signal[o] || signal >= b.output_signal[o] + b.output_width[o]) continue;
          const auto& u = b.block->outputs_decl()[o].units;
          const std::size_t k = static_cast<std::size_t>(signal - b.output_signal[o]);
          if (u.size() == 1) unit = u[0];
          else if (k < u.size()) unit = u[k];
        }
      }
      units.push_back(unit);
    }
  }
  return units;
}

PyResult run(const PyDiagram& diagram, const py::dict& extra) {
  auto compiled = diagram.compile(diagram.with(extra));
  SimulationResult r;
  {
    py::gil_scoped_release release;
    Simulator sim(*compiled);
    r = sim.run();
  }
  if (!r.ok) throw RunError(r.error);
  PyResult out;
  out.columns = r.columns;
  out.units = column_units(*compiled);
  if (out.units.size() != out.columns.size()) out.units.resize(out.columns.size());
  const auto rows = static_cast<py::ssize_t>(r.rows()), cols = static_cast<py::ssize_t>(r.columns.size());
  out.data = py::array_t<double>({rows, cols});
  std::copy(r.data.begin(), r.data.end(), out.data.mutable_data());
  out.stats = r.stats;
  return out;
}

#ifdef AEROBLOCKS_HAVE_HDF5
// A results file of `aeroblocks run --out run.h5` (results/hdf5_results.h): the result and
// the run's context.
py::tuple read_h5(const std::string& path) {
  results::RunContext context;
  const SimulationResult r = results::read_hdf5(path, &context);
  PyResult out;
  out.columns = r.columns;
  out.units = r.units;
  const auto rows = static_cast<py::ssize_t>(r.rows()), cols = static_cast<py::ssize_t>(r.columns.size());
  out.data = py::array_t<double>({rows, cols});
  std::copy(r.data.begin(), r.data.end(), out.data.mutable_data());
  out.stats = r.stats;
  py::dict c;
  c["program"] = context.program;
  c["diagram"] = context.diagram;
  c["diagram_fnv1a64"] = context.diagram_hash;
  c["overrides"] = context.overrides;
  c["solver"] = r.stats.method;
  c["ok"] = r.ok;
  c["error"] = r.error;
  return py::make_tuple(out, c);
}
#endif

py::array_t<double> matrix(const Eigen::MatrixXd& m) {
  py::array_t<double> a({static_cast<py::ssize_t>(m.rows()), static_cast<py::ssize_t>(m.cols())});
  for (Eigen::Index i = 0; i < m.rows(); ++i)
    for (Eigen::Index j = 0; j < m.cols(); ++j) a.mutable_at(i, j) = m(i, j);
  return a;
}
py::array_t<double> vector(const Eigen::VectorXd& v) {
  py::array_t<double> a(static_cast<py::ssize_t>(v.size()));
  for (Eigen::Index i = 0; i < v.size(); ++i) a.mutable_at(i) = v(i);
  return a;
}

py::dict linearize(const PyDiagram& diagram, const std::vector<std::string>& inputs, const std::vector<std::string>& outputs,
                   const std::string& about, const std::string& discrete, const py::dict& extra) {
  analysis::LinearizeOptions o;
  o.inputs = inputs;
  o.outputs = outputs;
  if (about == "initial") o.about = analysis::OperatingPoint::kInitial;
  else if (about == "equilibrium") o.about = analysis::OperatingPoint::kEquilibrium;
  else throw InputError(ErrorLocation{diagram.file(), "", "about"}, "expected \"initial\" or \"equilibrium\", got \"" + about + "\"");
  if (discrete == "refuse") o.discrete = analysis::DiscretePolicy::kRefuse;
  else if (discrete == "hold") o.discrete = analysis::DiscretePolicy::kHold;
  else throw InputError(ErrorLocation{diagram.file(), "", "discrete"}, "expected \"refuse\" or \"hold\", got \"" + discrete + "\"");
  const auto spec = diagram.spec(diagram.with(extra));
  analysis::LinearModel m;
  {
    py::gil_scoped_release release;
    m = analysis::linearize(spec, o);
  }
  py::dict d;
  d["A"] = matrix(m.A);
  d["B"] = matrix(m.B);
  d["C"] = matrix(m.C);
  d["D"] = matrix(m.D);
  d["x0"] = vector(m.x0);
  d["u0"] = vector(m.u0);
  d["y0"] = vector(m.y0);
  d["t0"] = m.t0;
  d["states"] = m.state_names;
  d["state_labels"] = m.state_labels;
  d["inputs"] = m.input_names;
  d["outputs"] = m.output_names;
  d["about"] = m.about;
  d["held_discrete"] = m.held_discrete;
  return d;
}

py::dict flutter(const PyDiagram& diagram, const std::string& parameter, const std::vector<double>& values,
                 const py::dict& extra) {
  if (values.size() < 2)
    throw InputError(ErrorLocation{diagram.file(), "", "values"}, "expected at least two values of " + parameter);
  auto source = std::make_shared<const analysis::DiagramSource>(diagram.document(), diagram.file());
  analysis::FlutterOptions o;
  o.parameter = parameter;
  o.values = values;
  o.overrides = diagram.with(extra);
  analysis::FlutterResult r;
  {
    py::gil_scoped_release release;
    r = analysis::FlutterAnalysis(source, o).run();
  }
  const auto n = static_cast<py::ssize_t>(r.tracks.p.size());
  const auto modes = static_cast<py::ssize_t>(r.tracks.num_modes());
  py::array_t<std::complex<double>> lambda({modes, n});
  py::array_t<double> g({modes, n}), f({modes, n});
  for (py::ssize_t m = 0; m < modes; ++m)
    for (py::ssize_t k = 0; k < n; ++k) {
      const auto s = r.tracks.lambda[m][k];
      lambda.mutable_at(m, k) = s;
      g.mutable_at(m, k) = r.g(static_cast<int>(m), static_cast<std::size_t>(k));
      f.mutable_at(m, k) = analysis::frequency_hz(s);
    }
  std::vector<std::string> names;
  for (const auto& mi : r.modes) names.push_back(mi.name);
  py::list crossings;
  for (const auto& c : r.crossings) {
    py::dict cd;
    cd["kind"] = c.kind == analysis::Crossing::Kind::kFlutter ? "flutter" : "divergence";
    cd["value"] = c.value;
    cd["mode"] = c.mode;
    cd["mode_name"] = c.mode_name;
    cd["eigenvalue"] = c.lambda;
    cd["frequency_hz"] = analysis::frequency_hz(c.lambda);
    crossings.append(cd);
  }
  py::dict d;
  d["parameter"] = r.parameter;
  d["parameter_key"] = r.parameter_key;
  d["values"] = py::array_t<double>(n, r.tracks.p.data());
  d["eigenvalues"] = lambda;
  d["g"] = g;
  d["frequency_hz"] = f;
  d["modes"] = names;
  d["reported"] = r.reported;
  d["crossings"] = crossings;
  const auto* first = r.first_flutter();
  d["flutter_value"] = first ? py::cast(first->value) : py::none();
  d["damping_definition"] = r.damping_definition;
  return d;
}

}  // namespace

PYBIND11_MODULE(_aeroblocks, m) {
  m.doc() = "aeroblocks: block-diagram simulation for aeroservoelasticity (compiled part)";
  static py::exception<InputError> input_error(m, "InputError", PyExc_ValueError);
  static py::exception<RunError> run_error(m, "RunError", PyExc_RuntimeError);
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const InputError& e) {
      PyErr_SetString(input_error.ptr(), e.what());
    } catch (const RunError& e) {
      PyErr_SetString(run_error.ptr(), e.what());
    }
  });

  py::class_<SimulationStats>(m, "Stats")
      .def_readonly("sample_hits", &SimulationStats::sample_hits)
      .def_readonly("critical_hits", &SimulationStats::critical_hits)
      .def_readonly("events", &SimulationStats::events)
      .def_readonly("solver_steps", &SimulationStats::solver_steps)
      .def_readonly("rhs_evaluations", &SimulationStats::rhs_evaluations)
      .def_readonly("rows", &SimulationStats::rows)
      .def_readonly("wall_seconds", &SimulationStats::wall_seconds)
      .def_readonly("method", &SimulationStats::method)
      .def("__repr__", [](const SimulationStats& s) {
        return "<aeroblocks.Stats " + s.method + ": " + std::to_string(s.solver_steps) + " steps, " +
               std::to_string(s.sample_hits) + " hits, " + std::to_string(s.wall_seconds) + " s>";
      });

  py::class_<PyResult>(m, "_Result")
      .def_readonly("columns", &PyResult::columns)
      .def_readonly("units", &PyResult::units)
      .def_readonly("data", &PyResult::data)
      .def_readonly("stats", &PyResult::stats);

  py::class_<PyDiagram>(m, "_Diagram")
      .def_static("load", &PyDiagram::load, py::arg("path"))
      .def_static("from_json", &PyDiagram::from_json, py::arg("text"), py::arg("file") = "<memory>")
      .def("set", &PyDiagram::set, py::arg("name"), py::arg("value"))
      .def("set_many", &PyDiagram::set_many, py::arg("values"))
      .def("unset", &PyDiagram::unset, py::arg("name"))
      .def_property_readonly("overrides", &PyDiagram::overrides)
      .def_property_readonly("parameters", &PyDiagram::parameters)
      .def_property_readonly("name", &PyDiagram::name)
      .def_property_readonly("file", &PyDiagram::file)
      .def("to_json", &PyDiagram::json_text)
      .def("validate", [](const PyDiagram& d) { d.compile(); })
      .def("blocks", [](const PyDiagram& d) {
        std::vector<std::pair<std::string, std::string>> out;
        const auto compiled = d.compile();
        for (const auto& b : compiled->blocks) out.emplace_back(b.id, b.block->type());
        return out;
      })
      .def("run", &run, py::arg("overrides") = py::dict())
      .def("linearize", &linearize, py::arg("inputs") = std::vector<std::string>{},
           py::arg("outputs") = std::vector<std::string>{}, py::arg("about") = "initial", py::arg("discrete") = "refuse",
           py::arg("overrides") = py::dict())
      .def("flutter", &flutter, py::arg("parameter"), py::arg("values"), py::arg("overrides") = py::dict());

  m.def("block_types", [] { return BlockRegistry::global().types(); });
#ifdef AEROBLOCKS_HAVE_HDF5
  m.def("_read_h5", &read_h5, py::arg("path"));
#endif
}
