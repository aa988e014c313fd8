#include "analysis/design.h"

#include "analysis/point_map.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <fstream>
#include <limits>

#include "runtime/core/errors.h"
#include "runtime/core/params.h"
#include "runtime/core/atomic_file.h"
#include "runtime/graph/diagram_spec.h"
#include "runtime/core/number_text.h"
#include "runtime/sim/simulator.h"
#include "analysis/modes.h"


namespace aeroblocks::analysis {

namespace {

constexpr double kFailedJ = 1e30;  // J of gains whose closed loop cannot be evaluated

// The refusals of the target and objectives files' readers: the file and the field named.
struct FieldChecks {
  const std::string& file;
  [[noreturn]] void fail(const std::string& field, const std::string& message) const {
    throw InputError(ErrorLocation{file, "", field}, message);
  }
  double number(const nlohmann::json& v, const std::string& field) const {
    if (!v.is_number()) fail(field, "expected a number, got " + v.dump());
    const double x = v.get<double>();
    if (!std::isfinite(x)) fail(field, "expected a finite number");
    return x;
  }
};

std::string vector_text(const Eigen::VectorXd& v) {
  std::string s = "[";
  for (Eigen::Index i = 0; i < v.size(); ++i) s += (i ? "," : "") + override_number(v[i]);
  return s + "]";
}

}  // namespace

// ------------------------------------------------------------------ target

double TargetMode::g_at(double value) const {
  if (value <= table.front().first) return table.front().second;
  if (value >= table.back().first) return table.back().second;
  for (std::size_t i = 1; i < table.size(); ++i) {
    if (value <= table[i].first) {
      const auto [v0, g0] = table[i - 1];
      const auto [v1, g1] = table[i];
      return g0 + (g1 - g0) * (value - v0) / (v1 - v0);
    }
  }
  return table.back().second;
}

DesignTarget parse_target(const nlohmann::json& doc, const std::string& file) {
  const FieldChecks checks{file};
  auto fail = [&](const std::string& field, const std::string& message) -> void { checks.fail(field, message); };
  auto number = [&](const nlohmann::json& v, const std::string& field) { return checks.number(v, field); };
  if (!doc.is_object()) fail("/", "expected a JSON object");
  if (doc.value("format", "") != "aeroblocks-target/1")
    fail("format", "expected \"aeroblocks-target/1\"");
  static const std::vector<std::string> known = {"format", "description", "parameter", "sweep", "D_max",
                                                 "gain_limit", "other_modes_g_max", "modes", "tunable"};
  for (auto it = doc.begin(); it != doc.end(); ++it)
    if (std::find(known.begin(), known.end(), it.key()) == known.end())
      fail(it.key(), "unknown member" + did_you_mean(it.key(), known));
  DesignTarget t;
  t.file = file;
  t.description = doc.value("description", "");
  if (doc.contains("parameter")) {
    if (!doc["parameter"].is_string()) fail("parameter", "expected a parameter name such as \"V\"");
    t.parameter = doc["parameter"].get<std::string>();
  }
  if (!doc.contains("sweep") || !doc["sweep"].is_object()) fail("sweep", "expected {\"from\": .., \"to\": .., \"step\": ..}");
  const auto& s = doc["sweep"];
  for (const char* k : {"from", "to", "step"})
    if (!s.contains(k)) fail(std::string("sweep/") + k, "missing");
  t.values = sweep_values(number(s["from"], "sweep/from"), number(s["to"], "sweep/to"), number(s["step"], "sweep/step"),
                          file + ": sweep");
  if (!doc.contains("D_max")) fail("D_max", "missing: the gain norm that scales the gain terms of J");
  t.d_max = number(doc["D_max"], "D_max");
  if (!(t.d_max > 0)) fail("D_max", "expected a positive number");
  t.gain_limit = doc.contains("gain_limit") ? number(doc["gain_limit"], "gain_limit") : 2.0 * t.d_max;
  if (!(t.gain_limit > 0)) fail("gain_limit", "expected a positive number");
  if (doc.contains("other_modes_g_max")) {
    if (doc["other_modes_g_max"].is_null()) t.other_modes_g_max.reset();
    else t.other_modes_g_max = number(doc["other_modes_g_max"], "other_modes_g_max");
  }
  if (doc.contains("tunable")) {
    const auto& tu = doc["tunable"];
    if (!tu.is_object()) fail("tunable", "expected {\"proportional\": \"BLOCK.PARAM\", \"integral\": \"BLOCK.PARAM\"}");
    for (auto it = tu.begin(); it != tu.end(); ++it)
      if (it.key() != "proportional" && it.key() != "integral") fail("tunable/" + it.key(), "unknown member (expected proportional, integral)");
    for (const char* k : {"proportional", "integral"}) {
      const std::string f = std::string("tunable/") + k;
      if (!tu.contains(k) || !tu[k].is_string()) fail(f, "expected \"BLOCK.PARAM\"");
      const std::string v = tu[k].get<std::string>();
      const auto dot = v.find('.');
      if (dot == std::string::npos || dot == 0 || dot + 1 == v.size()) fail(f, "expected \"BLOCK.PARAM\", got \"" + v + "\"");
      (std::string(k) == "proportional" ? t.proportional : t.integral) = v;
    }
  }
  if (!doc.contains("modes") || !doc["modes"].is_array() || doc["modes"].empty())
    fail("modes", "expected a non-empty list of target modes");
  for (std::size_t i = 0; i < doc["modes"].size(); ++i) {
    const auto& m = doc["modes"][i];
    const std::string where = "modes/" + std::to_string(i);
    if (!m.is_object()) fail(where, "expected an object");
    TargetMode mode;
    mode.name = m.value("name", "mode " + std::to_string(i + 1));
    if (!m.contains("frequency_hz")) fail(where + "/frequency_hz", "missing: the mode's frequency at the first sweep value");
    mode.frequency_hz = number(m["frequency_hz"], where + "/frequency_hz");
    if (!(mode.frequency_hz > 0)) fail(where + "/frequency_hz", "expected a positive frequency");
    const std::string penalty = m.value("penalty", "match");
    if (penalty != "match" && penalty != "at_most") fail(where + "/penalty", "expected \"match\" or \"at_most\"");
    mode.at_most = penalty == "at_most";
    if (!m.contains("g") || !m["g"].is_array() || m["g"].empty())
      fail(where + "/g", "expected a list of [value, g] points");
    for (std::size_t k = 0; k < m["g"].size(); ++k) {
      const auto& pt = m["g"][k];
      const std::string f = where + "/g/" + std::to_string(k);
      if (!pt.is_array() || pt.size() != 2) fail(f, "expected [value, g]");
      mode.table.emplace_back(number(pt[0], f + "/0"), number(pt[1], f + "/1"));
      if (k > 0 && !(mode.table[k].first > mode.table[k - 1].first)) fail(f, "the values must increase");
    }
    t.modes.push_back(std::move(mode));
  }
  return t;
}

DesignTarget read_target(const std::filesystem::path& path) {
  const auto doc = read_json_file(path);
  return parse_target(nlohmann::json::parse(doc.dump()), path.string());
}

// ------------------------------------------------------------------ J

GainDesign::GainDesign(std::shared_ptr<const DiagramSource> source, DesignSetup setup)
    : source_(std::move(source)), setup_(std::move(setup)) {
  const auto& target = setup_.target;
  key_ = source_->resolve_parameter(target.parameter);
  auto compiled = source_->compile(setup_.overrides);
  if (!target.proportional.empty()) {
    // Declared parameter paths: no block type is assumed.
    if (!setup_.controller.empty())
      throw InputError(ErrorLocation{target.file, "", "--controller"}, "the target declares its tunable parameters (\"tunable\"); drop --controller");
    const auto& doc = source_->document();
    std::vector<std::string> ids;
    for (const auto& cb : compiled->blocks) ids.push_back(cb.id);
    int widths[2] = {0, 0};
    const std::string* paths[2] = {&target.proportional, &target.integral};
    for (int k = 0; k < 2; ++k) {
      const std::string& path = *paths[k];
      const std::string block = path.substr(0, path.find('.')), param = path.substr(path.find('.') + 1);
      const std::string field = k == 0 ? "tunable/proportional" : "tunable/integral";
      const nlohmann::ordered_json* value = nullptr;
      if (doc.contains("blocks") && doc["blocks"].is_array())
        for (const auto& b : doc["blocks"])
          if (b.value("id", "") == block && b.contains("params") && b["params"].contains(param)) value = &b["params"][param];
      if (value == nullptr)
        throw InputError(ErrorLocation{target.file, block, field},
                         "no block '" + block + "' setting '" + param + "' in " + source_->file() + did_you_mean(block, ids));
      if (value->is_number()) widths[k] = 1;
      else if (value->is_array() && !value->empty() && std::all_of(value->begin(), value->end(), [](const auto& e) { return e.is_number(); }))
        widths[k] = static_cast<int>(value->size());
      else
        throw InputError(ErrorLocation{target.file, block, field}, "'" + path + "' is " + value->dump() + ": expected a number or a list of numbers");
    }
    if (widths[0] != widths[1])
      throw InputError(ErrorLocation{target.file, "", "tunable/integral"},
                       "D_P has " + std::to_string(widths[0]) + " values and D_I " + std::to_string(widths[1]) + ": J pairs them, they must match");
    controller_ = target.proportional.substr(0, target.proportional.find('.'));
    kp_path_ = target.proportional;
    ki_path_ = target.integral;
    n_ = widths[0];
  } else {
    // The controller: the named block, or the diagram's only control.pi.
    std::vector<std::string> pis;
    for (const auto& cb : compiled->blocks)
      if (cb.block->type() == "control.pi") pis.push_back(cb.id);
    if (setup_.controller.empty()) {
      if (pis.size() != 1)
        throw InputError(ErrorLocation{source_->file(), "", "--controller"},
                         pis.empty() ? "the diagram has no control.pi block to design (or declare \"tunable\" paths in the target)"
                                     : "the diagram has " + std::to_string(pis.size()) + " control.pi blocks; choose one with --controller");
      controller_ = pis.front();
    } else {
      controller_ = setup_.controller;
      if (std::find(pis.begin(), pis.end(), controller_) == pis.end())
        throw InputError(ErrorLocation{source_->file(), controller_, "--controller"},
                         "no control.pi block with this id" + did_you_mean(controller_, pis));
    }
    const auto& pi = compiled->blocks[static_cast<std::size_t>(compiled->find_block(controller_))];
    if (pi.kind == RateKind::kDiscrete)
      throw InputError(ErrorLocation{source_->file(), controller_, "sample_time"},
                       "the target-V-g design works on the continuous loop; remove the controller's sample_time (or design the analog twin), "
                       "or give an \"aeroblocks-objectives/1\" file (--target, docs/analysis.md), whose design takes the sampled-data loop");
    n_ = pi.input_width.front();
    kp_path_ = controller_ + ".kp";
    ki_path_ = controller_ + ".ki";
  }

  Eigen::VectorXd scale = Eigen::VectorXd::Constant(num_gains(), target.gain_limit);
  StructureOptions so;
  so.gain_scale = scale;
  model_ = std::make_unique<ParametricStateMatrix>(
      [this](double v, const Eigen::VectorXd& g) { return direct(v, g); }, target.values.front(), target.values.back(), so);
  if (model_->structured()) {
    terms_.resize(target.values.size());
    for (std::size_t k = 0; k < target.values.size(); ++k) model_->terms(target.values[k], terms_[k]);
  }
  const Eigen::MatrixXd A0 = model_->evaluate(target.values.front());
  zero_tolerance_ = 1e-9 * std::max(1.0, A0.cwiseAbs().maxCoeff());
  target_norm2_ = 0.0;
  for (const auto& m : target.modes)
    for (double v : target.values) {
      target_g_.push_back(m.g_at(v));
      target_norm2_ += target_g_.back() * target_g_.back();
    }
  if (!(target_norm2_ > 0))
    throw InputError(ErrorLocation{target.file, "", "modes"}, "the target damping is zero everywhere: ||g_target|| must be > 0");
}

std::vector<Override> GainDesign::gain_overrides(const Eigen::VectorXd& gains) const {
  std::vector<Override> o = setup_.overrides;
  o.push_back({kp_path_, vector_text(gains.head(n_))});
  o.push_back({ki_path_, vector_text(gains.tail(n_))});
  return o;
}

Eigen::MatrixXd GainDesign::direct(double value, const Eigen::VectorXd& gains) const {
  auto o = gain_overrides(gains);
  o.push_back({key_, override_number(value)});
  Linearizer lin(source_->compile(o), setup_.linearize);
  return lin.state_matrix();
}

JTerms GainDesign::evaluate(const Eigen::VectorXd& gains, DesignCurves* curves) const {
  const auto& target = setup_.target;
  const std::size_t nv = target.values.size(), nm = target.modes.size();
  JTerms t;
  t.proportional = 0.5 * gains.head(n_).squaredNorm() / (target.d_max * target.d_max);
  t.integral = 0.5 * gains.tail(n_).squaredNorm() / (target.d_max * target.d_max);
  if (curves) {
    curves->g.assign(nm, std::vector<double>(nv, NAN));
    curves->f_hz.assign(nm, std::vector<double>(nv, NAN));
  }
  const int n = model_->size();
  Eigen::MatrixXd A(n, n);
  Eigen::EigenSolver<Eigen::MatrixXd> solver(n);
  std::vector<Complex> eig(static_cast<std::size_t>(n));
  ModeTracker tracker;
  std::vector<int> chosen(nm, -1);
  std::vector<char> is_target(static_cast<std::size_t>(n), 0);
  double mismatch = 0.0, others = 0.0;
  for (std::size_t k = 0; k < nv; ++k) {
    if (model_->structured()) {
      A = terms_[k][0];
      for (int j = 0; j < num_gains(); ++j) A.noalias() += gains[j] * terms_[k][static_cast<std::size_t>(j) + 1];
    } else {
      A = direct(target.values[k], gains);
    }
    solver.compute(A, false);
    if (solver.info() != Eigen::Success || !A.allFinite()) {
      t.damping = kFailedJ;
      t.J = kFailedJ;
      return t;
    }
    for (int i = 0; i < n; ++i) eig[static_cast<std::size_t>(i)] = solver.eigenvalues()[i];
    std::sort(eig.begin(), eig.end(), [](Complex a, Complex b) {
      return a.imag() != b.imag() ? a.imag() > b.imag() : a.real() > b.real();
    });
    if (k == 0) {
      tracker.start(target.values[k], eig);
      // Each target mode: the free oscillatory mode nearest its frequency.
      for (std::size_t m = 0; m < nm; ++m) {
        double best = INFINITY;
        for (int i = 0; i < n; ++i) {
          const Complex s = eig[static_cast<std::size_t>(i)];
          if (!(s.imag() > 0.0) || is_target[static_cast<std::size_t>(i)]) continue;
          const double d = std::abs(frequency_hz(s) - target.modes[m].frequency_hz);
          if (d < best) best = d, chosen[m] = i;
        }
        if (chosen[m] < 0) {
          t.damping = kFailedJ;
          t.J = kFailedJ;
          return t;
        }
        is_target[static_cast<std::size_t>(chosen[m])] = 1;
      }
    } else {
      tracker.step(target.values[k], eig);
    }
    const auto& now = tracker.current();
    for (std::size_t m = 0; m < nm; ++m) {
      const Complex s = now[static_cast<std::size_t>(chosen[m])];
      const double g = damping_g(s, zero_tolerance_);
      const double gt = target_g_[m * nv + k];
      const double e = target.modes[m].at_most ? std::max(0.0, g - gt) : g - gt;
      mismatch += e * e;
      if (curves) {
        curves->g[m][k] = g;
        curves->f_hz[m][k] = frequency_hz(s);
      }
    }
    if (target.other_modes_g_max) {
      for (int i = 0; i < n; ++i) {
        if (is_target[static_cast<std::size_t>(i)]) continue;
        const Complex s = now[static_cast<std::size_t>(i)];
        if (s.imag() < 0.0) continue;  // count each conjugate pair once
        // A target mode's conjugate partner is skipped by the sign test above.
        const double excess = damping_g(s, zero_tolerance_) - *target.other_modes_g_max;
        if (excess > 0.0) others += excess * excess;
      }
    }
  }
  t.other_modes = 0.5 * others / target_norm2_;
  t.damping = 0.5 * (mismatch + others) / target_norm2_;
  t.J = t.damping + t.proportional + t.integral;
  if (!std::isfinite(t.J)) t.J = kFailedJ;
  return t;
}

FlutterResult GainDesign::flutter(const Eigen::VectorXd& gains) const {
  FlutterOptions f;
  f.parameter = setup_.target.parameter;
  f.values = setup_.target.values;
  f.overrides = gain_overrides(gains);
  f.linearize = setup_.linearize;
  FlutterAnalysis analysis(source_, f);
  return analysis.run();
}

// ------------------------------------------------------------------ genetic algorithm

DesignResult optimize(const GainDesign& design, const GaOptions& options) {
  const auto started = std::chrono::steady_clock::now();
  if (options.islands < 1) throw InputError(ErrorLocation{"", "", "--islands"}, "expected at least 1 island");
  if (options.generations < 1) throw InputError(ErrorLocation{"", "", "--generations"}, "expected at least 1 generation");
  if (options.population < 4 * options.islands)
    throw InputError(ErrorLocation{"", "", "--population"},
                     "expected at least 4 individuals per island (" + std::to_string(4 * options.islands) + ")");
  GaProblem problem;
  problem.dimension = design.num_gains();
  problem.bound = design.target().gain_limit;  // the box |gain| <= gain_limit
  problem.fitness = [&design](const std::vector<double>& x) {
    return design.evaluate(Eigen::Map<const Eigen::VectorXd>(x.data(), static_cast<Eigen::Index>(x.size()))).J;
  };
  const GaOutcome outcome = run_genetic_algorithm(problem, options);

  DesignResult result;
  result.gains = Eigen::Map<const Eigen::VectorXd>(outcome.best_x.data(), static_cast<Eigen::Index>(outcome.best_x.size()));
  result.terms = design.evaluate(result.gains);
  result.evaluations = outcome.evaluations;
  result.best_by_generation = outcome.best_by_generation;
  result.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  return result;
}

void write_gain_paths(const std::filesystem::path& path, const std::string& proportional, const std::string& integral,
                      const Eigen::VectorXd& kp, const Eigen::VectorXd& ki) {
  std::vector<TunableParameter> t(2);
  const std::string* paths[2] = {&proportional, &integral};
  for (int k = 0; k < 2; ++k) {
    t[k].path = *paths[k];
    t[k].block = paths[k]->substr(0, paths[k]->find('.'));
    t[k].param = paths[k]->substr(paths[k]->find('.') + 1);
    t[k].width = static_cast<int>((k == 0 ? kp : ki).size());
    t[k].is_list = true;
  }
  Eigen::VectorXd x(kp.size() + ki.size());
  x << kp, ki;
  write_parameters(path, t, x);
}

void write_gains(const std::filesystem::path& path, const std::string& controller, const Eigen::VectorXd& kp,
                 const Eigen::VectorXd& ki) {
  nlohmann::ordered_json doc = read_json_file(path);
  bool found = false;
  if (doc.contains("blocks") && doc["blocks"].is_array()) {
    for (auto& b : doc["blocks"]) {
      if (b.value("id", "") != controller) continue;
      auto& params = b["params"];
      params["kp"] = std::vector<double>(kp.data(), kp.data() + kp.size());
      params["ki"] = std::vector<double>(ki.data(), ki.data() + ki.size());
      found = true;
    }
  }
  if (!found) throw InputError(ErrorLocation{path.string(), controller, "--write-gains"}, "no block with this id in the file");
  write_file_atomically(path, doc.dump(2) + "\n");  // a reader sees the old or the new file
}

}  // namespace aeroblocks::analysis

// ====================================================================== multi-objective

namespace aeroblocks::analysis {

namespace {

constexpr double kNoGainMargin = 100.0;   // dB, a loop whose phase never reaches -180 deg
constexpr double kNoPhaseMargin = 180.0;  // deg, a loop whose gain never reaches 1

}  // namespace

double DesignConstraint::violation(double v) const {
  if (!std::isfinite(v)) return 1e6;
  double out = 0.0;
  if (v < at_least) out += (at_least - v) / std::max(1.0, std::abs(at_least));
  if (v > at_most) out += (v - at_most) / std::max(1.0, std::abs(at_most));
  return out;
}

bool is_objectives_file(const std::filesystem::path& path) {
  const auto doc = read_json_file(path);
  return doc.is_object() && doc.value("format", "") == "aeroblocks-objectives/1";
}

ObjectivesFile parse_objectives(const nlohmann::json& doc, const std::string& file) {
  const FieldChecks checks{file};
  auto fail = [&](const std::string& field, const std::string& message) -> void { checks.fail(field, message); };
  auto number = [&](const nlohmann::json& v, const std::string& field) { return checks.number(v, field); };
  auto sweep = [&](const nlohmann::json& s, const std::string& field) {
    if (!s.is_object()) fail(field, "expected {\"from\": .., \"to\": .., \"step\": ..}");
    for (const char* k : {"from", "to", "step"})
      if (!s.contains(k)) fail(field + "/" + k, "missing");
    return sweep_values(number(s["from"], field + "/from"), number(s["to"], field + "/to"), number(s["step"], field + "/step"),
                        file + ": " + field);
  };
  if (!doc.is_object()) fail("/", "expected a JSON object");
  if (doc.value("format", "") != "aeroblocks-objectives/1") fail("format", "expected \"aeroblocks-objectives/1\"");
  static const std::vector<std::string> known = {"format", "description", "parameter", "sweep", "tunable", "objectives", "constraints"};
  for (auto it = doc.begin(); it != doc.end(); ++it)
    if (std::find(known.begin(), known.end(), it.key()) == known.end()) fail(it.key(), "unknown member" + did_you_mean(it.key(), known));
  ObjectivesFile f;
  f.file = file;
  f.description = doc.value("description", "");
  if (doc.contains("parameter")) {
    if (!doc["parameter"].is_string()) fail("parameter", "expected a parameter name such as \"V\"");
    f.parameter = doc["parameter"].get<std::string>();
  }
  if (!doc.contains("sweep")) fail("sweep", "missing: the values of the parameter where the closed loop is analysed");
  f.values = sweep(doc["sweep"], "sweep");
  if (f.values.size() < 2) fail("sweep", "expected at least two values");

  if (!doc.contains("tunable") || !doc["tunable"].is_array() || doc["tunable"].empty())
    fail("tunable", "expected a non-empty list of {\"param\": \"BLOCK.PARAM\", \"bound\": B} (or \"lower\"/\"upper\")");
  for (std::size_t i = 0; i < doc["tunable"].size(); ++i) {
    const auto& t = doc["tunable"][i];
    const std::string where = "tunable/" + std::to_string(i);
    if (!t.is_object() || !t.contains("param") || !t["param"].is_string()) fail(where + "/param", "expected \"BLOCK.PARAM\"");
    for (auto it = t.begin(); it != t.end(); ++it)
      if (it.key() != "param" && it.key() != "bound" && it.key() != "lower" && it.key() != "upper")
        fail(where + "/" + it.key(), "unknown member (expected param, bound, lower, upper)");
    TunableParameter p;
    p.path = t["param"].get<std::string>();
    const auto dot = p.path.find('.');
    if (dot == std::string::npos || dot == 0 || dot + 1 == p.path.size()) fail(where + "/param", "expected \"BLOCK.PARAM\", got \"" + p.path + "\"");
    p.block = p.path.substr(0, dot);
    p.param = p.path.substr(dot + 1);
    if (t.contains("bound")) {
      const double b = number(t["bound"], where + "/bound");
      if (!(b > 0)) fail(where + "/bound", "expected a positive number (the box |value| <= bound)");
      p.lower = -b, p.upper = b;
    } else {
      if (!t.contains("lower") || !t.contains("upper")) fail(where + "/bound", "missing: give bound, or lower and upper");
      p.lower = number(t["lower"], where + "/lower");
      p.upper = number(t["upper"], where + "/upper");
      if (!(p.upper > p.lower)) fail(where + "/upper", "expected upper > lower");
    }
    f.tunable.push_back(p);
  }

  auto quantity = [&](const nlohmann::json& q, const std::string& where, bool constraint) {
    if (!q.is_object() || !q.contains("kind") || !q["kind"].is_string())
      fail(where + "/kind", "expected one of flutter_speed, gain_norm, min_gain_margin, min_phase_margin, peak");
    DesignQuantity d;
    d.field = where;
    const std::string kind = q["kind"].get<std::string>();
    static const std::vector<std::string> kinds = {"flutter_speed", "gain_norm", "min_gain_margin", "min_phase_margin", "peak"};
    if (kind == "flutter_speed") d.kind = QuantityKind::kFlutterSpeed;
    else if (kind == "gain_norm") d.kind = QuantityKind::kGainNorm;
    else if (kind == "min_gain_margin") d.kind = QuantityKind::kGainMargin;
    else if (kind == "min_phase_margin") d.kind = QuantityKind::kPhaseMargin;
    else if (kind == "peak") d.kind = QuantityKind::kPeak;
    else fail(where + "/kind", "unknown kind \"" + kind + "\"" + did_you_mean(kind, kinds));
    std::vector<std::string> allowed = {"kind", "name"};
    if (constraint) allowed.insert(allowed.end(), {"at_least", "at_most"});
    if (d.kind == QuantityKind::kGainMargin || d.kind == QuantityKind::kPhaseMargin) {
      allowed.insert(allowed.end(), {"break", "sweep"});
      if (!q.contains("break") || !q["break"].is_string()) fail(where + "/break", "expected the BLOCK.PORT where the loop is broken");
      d.break_port = q["break"].get<std::string>();
      if (!q.contains("sweep")) fail(where + "/sweep", "missing: the values of " + f.parameter + " where the margins are taken");
      d.values = sweep(q["sweep"], where + "/sweep");
    }
    if (d.kind == QuantityKind::kPeak) {
      allowed.insert(allowed.end(), {"record", "stop"});
      if (!q.contains("record") || !q["record"].is_string()) fail(where + "/record", "expected the name of a recorded column (\"delta\")");
      d.record = q["record"].get<std::string>();
      if (q.contains("stop")) {
        d.stop = number(q["stop"], where + "/stop");
        if (!(d.stop > 0)) fail(where + "/stop", "expected a positive time");
      }
    }
    for (auto it = q.begin(); it != q.end(); ++it)
      if (std::find(allowed.begin(), allowed.end(), it.key()) == allowed.end())
        fail(where + "/" + it.key(), "not a member of a " + kind + (constraint ? " constraint" : " objective") + did_you_mean(it.key(), allowed));
    d.name = q.contains("name") && q["name"].is_string() ? q["name"].get<std::string>() : kind;
    return d;
  };
  if (!doc.contains("objectives") || !doc["objectives"].is_array() || doc["objectives"].size() < 2)
    fail("objectives", "expected a list of at least two objectives");
  for (std::size_t i = 0; i < doc["objectives"].size(); ++i) {
    f.objectives.push_back(quantity(doc["objectives"][i], "objectives/" + std::to_string(i), false));
    for (std::size_t k = 0; k + 1 < f.objectives.size(); ++k)
      if (f.objectives[k].name == f.objectives.back().name)
        fail("objectives/" + std::to_string(i) + "/name", "two objectives are named \"" + f.objectives[k].name + "\": give one a \"name\"");
  }
  if (doc.contains("constraints")) {
    if (!doc["constraints"].is_array()) fail("constraints", "expected a list");
    for (std::size_t i = 0; i < doc["constraints"].size(); ++i) {
      const std::string where = "constraints/" + std::to_string(i);
      DesignConstraint c;
      c.quantity = quantity(doc["constraints"][i], where, true);
      const auto& j = doc["constraints"][i];
      if (j.contains("at_least")) c.at_least = number(j["at_least"], where + "/at_least");
      if (j.contains("at_most")) c.at_most = number(j["at_most"], where + "/at_most");
      if (!j.contains("at_least") && !j.contains("at_most")) fail(where + "/at_least", "missing: give at_least or at_most");
      f.constraints.push_back(c);
    }
  }
  return f;
}

ObjectivesFile read_objectives(const std::filesystem::path& path) {
  const auto doc = read_json_file(path);
  return parse_objectives(nlohmann::json::parse(doc.dump()), path.string());
}

// ------------------------------------------------------------------ affine models

struct ParetoDesign::AffineModel {
  LinearModel base;                 // at x = 0
  std::vector<LinearModel> slopes;  // d/dx_j (A, B, C, D)
  LinearModel at(const Eigen::VectorXd& x) const {
    LinearModel m = base;
    for (std::size_t j = 0; j < slopes.size(); ++j) {
      const double v = x[static_cast<Eigen::Index>(j)];
      if (v == 0.0) continue;
      m.A.noalias() += v * slopes[j].A;
      m.B.noalias() += v * slopes[j].B;
      m.C.noalias() += v * slopes[j].C;
      m.D.noalias() += v * slopes[j].D;
    }
    return m;
  }
};

struct ParetoDesign::LoopModels {
  std::string port;
  std::vector<double> values;
  int element = 0;
  LoopGrid grid;
  std::vector<AffineModel> models;  // per value
};

namespace {

double relative_mismatch(const LinearModel& a, const LinearModel& b) {
  auto one = [](const Eigen::MatrixXd& x, const Eigen::MatrixXd& y) {
    if (x.size() == 0) return 0.0;
    return (x - y).cwiseAbs().maxCoeff() / std::max(1.0, y.cwiseAbs().maxCoeff());
  };
  return std::max({one(a.A, b.A), one(a.B, b.B), one(a.C, b.C), one(a.D, b.D)});
}

// A mixed point of the box for the affine checks (fixed: the design is deterministic).
Eigen::VectorXd check_point(const std::vector<TunableParameter>& tunable, int dimension) {
  Eigen::VectorXd x(dimension);
  int k = 0;
  for (const auto& t : tunable)
    for (int i = 0; i < t.width; ++i, ++k) {
      const double f = 0.5 + 0.37 * std::sin(1.7 * (k + 1));  // in (0.13, 0.87)
      x[k] = t.lower + f * (t.upper - t.lower);
    }
  return x;
}

}  // namespace

ParetoDesign::ParetoDesign(std::shared_ptr<const DiagramSource> source, ObjectivesFile objectives, std::vector<Override> fixed,
                           LinearizeOptions linearize)
    : source_(std::move(source)), file_(std::move(objectives)), fixed_(std::move(fixed)), linearize_(linearize) {
  key_ = source_->resolve_parameter(file_.parameter);
  // The tunables' widths from the diagram as written (the block must exist and set the param).
  const auto& doc = source_->document();
  std::vector<std::string> ids;
  if (doc.contains("blocks") && doc["blocks"].is_array())
    for (const auto& b : doc["blocks"]) ids.push_back(b.value("id", ""));
  for (std::size_t i = 0; i < file_.tunable.size(); ++i) {
    auto& t = file_.tunable[i];
    const std::string where = "tunable/" + std::to_string(i) + "/param";
    const nlohmann::ordered_json* block = nullptr;
    if (doc.contains("blocks") && doc["blocks"].is_array())
      for (const auto& b : doc["blocks"])
        if (b.value("id", "") == t.block) block = &b;
    if (!block) throw InputError(ErrorLocation{file_.file, t.block, where}, "no block '" + t.block + "' in " + source_->file() + did_you_mean(t.block, ids));
    if (!block->contains("params") || !(*block)["params"].contains(t.param)) {
      std::vector<std::string> names;
      if (block->contains("params"))
        for (auto it = (*block)["params"].begin(); it != (*block)["params"].end(); ++it) names.push_back(it.key());
      throw InputError(ErrorLocation{file_.file, t.block, where},
                       "block '" + t.block + "' of " + source_->file() + " does not set '" + t.param + "' (a tunable must be written in the diagram, to give its width)" +
                           did_you_mean(t.param, names));
    }
    const auto& v = (*block)["params"][t.param];
    if (v.is_number()) t.width = 1, t.is_list = false;
    else if (v.is_array() && !v.empty() && std::all_of(v.begin(), v.end(), [](const auto& e) { return e.is_number(); }))
      t.width = static_cast<int>(v.size()), t.is_list = true;
    else
      throw InputError(ErrorLocation{file_.file, t.block, where}, "'" + t.path + "' is " + v.dump() + " in the diagram: a tunable must be a number or a list of numbers");
    for (std::size_t k = 0; k < i; ++k)
      if (file_.tunable[k].path == t.path) throw InputError(ErrorLocation{file_.file, t.block, where}, "'" + t.path + "' is declared twice");
    dimension_ += t.width;
  }
  for (const auto& q : file_.objectives) quantities_.push_back(&q);
  for (const auto& c : file_.constraints) quantities_.push_back(&c.quantity);

  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(dimension_);
  const Eigen::VectorXd mixed = check_point(file_.tunable, dimension_);
  auto linearize_at = [&](double value, const Eigen::VectorXd& x, const std::vector<Override>& extra_overrides = {}) {
    auto o = overrides(x);
    o.insert(o.end(), extra_overrides.begin(), extra_overrides.end());
    o.push_back({key_, override_number(value)});
    Linearizer lin(source_->compile(o), linearize_);
    return lin.linearize();
  };

  // The closed loop on the sweep.
  bool needs_flutter = false;
  for (const auto* q : quantities_) needs_flutter |= q->kind == QuantityKind::kFlutterSpeed;
  if (needs_flutter) {
    const LinearModel first = linearize_at(file_.values.front(), zero);
    sample_period_ = first.sample_period;
    zero_tolerance_ = sample_period_ > 0 ? 1e-7 / sample_period_ : 1e-9 * std::max(1.0, first.A.cwiseAbs().maxCoeff());
    Eigen::VectorXd scale(dimension_);
    {
      int k = 0;
      for (const auto& t : file_.tunable)
        for (int i = 0; i < t.width; ++i) scale[k++] = std::max(std::abs(t.lower), std::abs(t.upper));
    }
    if (sample_period_ == 0.0) {
      StructureOptions so;
      so.gain_scale = scale;
      auto direct = [this](double v, const Eigen::VectorXd& g) {
        auto o = overrides(g);
        o.push_back({key_, override_number(v)});
        Linearizer lin(source_->compile(o), linearize_);
        return lin.state_matrix();
      };
      polynomial_ = std::make_unique<ParametricStateMatrix>(direct, file_.values.front(), file_.values.back(), so);
      if (!polynomial_->structured()) polynomial_.reset();
    }
    closed_terms_.resize(file_.values.size());
    for (std::size_t k = 0; k < file_.values.size(); ++k) {
      auto& terms = closed_terms_[k];
      if (polynomial_) {
        polynomial_->terms(file_.values[k], terms);
        continue;
      }
      const Eigen::MatrixXd A0 = k == 0 ? first.A : linearize_at(file_.values[k], zero).A;
      terms.push_back(A0);
      for (int j = 0; j < dimension_; ++j) {
        Eigen::VectorXd e = zero;
        e[j] = scale[j];
        terms.push_back((linearize_at(file_.values[k], e).A - A0) / scale[j]);
      }
      // Verified at the first, middle and last values: the design is only as right as this.
      if (k == 0 || k == file_.values.size() / 2 || k + 1 == file_.values.size()) {
        Eigen::MatrixXd A = terms[0];
        for (int j = 0; j < dimension_; ++j) A += mixed[j] * terms[static_cast<std::size_t>(j) + 1];
        const Eigen::MatrixXd direct = linearize_at(file_.values[k], mixed).A;
        const double e = (A - direct).cwiseAbs().maxCoeff() / std::max(1.0, direct.cwiseAbs().maxCoeff());
        if (!(e < 1e-7))
          throw InputError(ErrorLocation{file_.file, "", "tunable"},
                           "the closed loop of " + source_->file() + " is not affine in the tunable parameters at " + file_.parameter + " = " +
                               override_number(file_.values[k]) + " (relative mismatch " + significant(e, 3) +
                               "): the design needs A = T0 + sum x_j Tj, as for gains of a linear law");
      }
    }
  }

  // The broken loops of the margin quantities (shared between quantities with the same port
  // and speeds).
  loop_of_.assign(quantities_.size(), -1);
  for (std::size_t qi = 0; qi < quantities_.size(); ++qi) {
    const auto& q = *quantities_[qi];
    if (q.kind != QuantityKind::kGainMargin && q.kind != QuantityKind::kPhaseMargin) continue;
    for (std::size_t l = 0; l < loops_.size(); ++l)
      if (loops_[l]->port == q.break_port && loops_[l]->values == q.values) loop_of_[qi] = static_cast<int>(l);
    if (loop_of_[qi] >= 0) continue;
    LoopOptions lo;
    lo.break_port = q.break_port;
    lo.overrides = fixed_;
    lo.linearize = linearize_;
    std::unique_ptr<LoopAnalysis> analysis;
    try {
      analysis = std::make_unique<LoopAnalysis>(source_, lo);
      // In a loop with the tunables as the diagram writes them (at zero gains it is open).
      analysis->model({{key_, override_number(q.values.front())}});
    } catch (const InputError& e) {
      // The file's field, with the diagram's message (no block, no port, not a loop).
      throw InputError(ErrorLocation{file_.file, e.where().block, q.field + "/break"}, e.what());
    }
    auto loops = std::make_unique<LoopModels>();
    loops->port = q.break_port;
    loops->values = q.values;
    loops->element = analysis->element();
    for (std::size_t k = 0; k < q.values.size(); ++k) {
      const Override at{key_, override_number(q.values[k])};
      auto model_at = [&](const Eigen::VectorXd& x) {
        std::vector<Override> extra;
        for (const auto& o : overrides(x)) extra.push_back(o);
        extra.push_back(at);
        try {
          return analysis->model(extra, false);
        } catch (const InputError& e) {
          throw InputError(ErrorLocation{file_.file, e.where().block, q.field + "/break"}, e.what());
        }
      };
      AffineModel m;
      m.base = model_at(zero);
      for (int j = 0; j < dimension_; ++j) {
        Eigen::VectorXd e = zero;
        e[j] = 1.0;
        LinearModel s = model_at(e);
        s.A -= m.base.A, s.B -= m.base.B, s.C -= m.base.C, s.D -= m.base.D;
        m.slopes.push_back(std::move(s));
      }
      if (k == 0 || k + 1 == q.values.size()) {
        const double e = relative_mismatch(m.at(mixed), model_at(mixed));
        if (!(e < 1e-7))
          throw InputError(ErrorLocation{file_.file, "", q.field + "/break"},
                           "the loop broken at " + q.break_port + " is not affine in the tunable parameters at " + file_.parameter + " = " +
                               override_number(q.values[k]) + " (relative mismatch " + significant(e, 3) + ")");
      }
      loops->models.push_back(std::move(m));
    }
    // One frequency grid for every evaluation: from the loops at x = 0 (and the mixed point),
    // two decades beyond their roots, 300 points; crossovers located to 1e-9.
    double slow = INFINITY, fast = 0.0;
    for (const auto& m : loops->models)
      for (const Eigen::MatrixXd& A : {m.base.A, m.at(mixed).A})
        for (const Complex& s : ordered_eigenvalues(A, m.base.sample_period)) {
          const double a = std::abs(s);
          if (a > 1e-6) slow = std::min(slow, a), fast = std::max(fast, a);
        }
    if (!std::isfinite(slow)) slow = fast = 1.0;
    const double T = loops->models.front().base.sample_period;
    loops->grid.points = 300;
    loops->grid.w_min = 1e-2 * slow;
    loops->grid.w_max = T > 0 ? M_PI / T * (1.0 - 1e-9) : 1e2 * fast;
    loops->grid.relative_tolerance = 1e-9;
    loop_of_[qi] = static_cast<int>(loops_.size());
    loops_.push_back(std::move(loops));
  }
  // A peak quantity must name a recorded column: checked once by a short run.
  for (const auto* q : quantities_)
    if (q->kind == QuantityKind::kPeak) {
      auto o = overrides(zero);
      o.push_back({"time.stop", override_number(std::min(q->stop > 0 ? q->stop : 1e-3, 1e-3))});
      auto d = source_->compile(o);
      Simulator sim(*d);
      const auto r = sim.run();
      if (r.column(q->record) < 0) {
        std::vector<std::string> columns(r.columns.begin(), r.columns.end());
        throw InputError(ErrorLocation{file_.file, "", q->field + "/record"},
                         "'" + q->record + "' is not a recorded column of " + source_->file() + did_you_mean(q->record, columns));
      }
    }
}

ParetoDesign::~ParetoDesign() = default;

std::string ParetoDesign::describe() const {
  std::string s = std::to_string(dimension_) + " tunable values";
  if (!closed_terms_.empty())
    s += std::string(", closed loop ") + (sample_period_ > 0 ? "sampled-data over " + significant(sample_period_, 4) + " s" : "continuous") + ", " +
         (polynomial_ ? polynomial_->describe() : std::string("affine in the tunables at each sweep value (verified)"));
  for (const auto& l : loops_) s += "; loop broken at " + l->port + " at " + std::to_string(l->values.size()) + " values (affine, verified)";
  return s;
}

std::vector<Override> ParetoDesign::overrides(const Eigen::VectorXd& x) const {
  std::vector<Override> o = fixed_;
  int k = 0;
  for (const auto& t : file_.tunable) {
    if (!t.is_list) {
      o.push_back({t.path, override_number(x[k++])});
      continue;
    }
    std::string s = "[";
    for (int i = 0; i < t.width; ++i) s += (i ? "," : "") + override_number(x[k++]);
    o.push_back({t.path, s + "]"});
  }
  return o;
}

double ParetoDesign::growth(const Eigen::MatrixXd& A) const {
  Eigen::EigenSolver<Eigen::MatrixXd> solver(A, false);
  if (solver.info() != Eigen::Success) return NAN;
  double largest = -INFINITY;
  for (Eigen::Index i = 0; i < A.rows(); ++i) {
    const Complex e = solver.eigenvalues()[i];
    const Complex s = sample_period_ > 0 ? s_from_z(e, sample_period_) : e;
    if (std::abs(s) <= zero_tolerance_) continue;  // structural zeros (integrators behind one input)
    largest = std::max(largest, s.real());
  }
  return largest;
}

double ParetoDesign::flutter_speed(const Eigen::VectorXd& x) const {
  if (!x.allFinite()) return NAN;
  const auto& values = file_.values;
  auto A_at = [&](std::size_t k) {
    Eigen::MatrixXd A = closed_terms_[k][0];
    for (int j = 0; j < dimension_; ++j) A.noalias() += x[j] * closed_terms_[k][static_cast<std::size_t>(j) + 1];
    return A;
  };
  double previous = growth(A_at(0));
  if (!std::isfinite(previous)) return NAN;
  if (previous > 0.0) return values.front();
  for (std::size_t k = 1; k < values.size(); ++k) {
    const double now = growth(A_at(k));
    if (!std::isfinite(now)) return NAN;
    if (now <= 0.0) {
      previous = now;
      continue;
    }
    if (!polynomial_) return values[k - 1] + (values[k] - values[k - 1]) * (-previous) / (now - previous);
    double a = values[k - 1], b = values[k];
    while (b - a > 1e-7 * b) {
      const double m = 0.5 * (a + b);
      (growth(polynomial_->evaluate(m, x)) > 0.0 ? b : a) = m;
    }
    return 0.5 * (a + b);
  }
  return values.back();
}

double ParetoDesign::margin(const LoopModels& loops, bool gain, const Eigen::VectorXd& x) const {
  double smallest = INFINITY;
  for (const auto& m : loops.models) {
    const LoopResult r = loop_margins(m.at(x), loops.element, loops.grid);
    const Margin& mg = gain ? r.gain : r.phase;
    smallest = std::min(smallest, mg.exists ? mg.value : gain ? kNoGainMargin : kNoPhaseMargin);
  }
  return smallest;
}

double ParetoDesign::peak(const DesignQuantity& q, const Eigen::VectorXd& x) const {
  auto o = overrides(x);
  if (q.stop > 0) o.push_back({"time.stop", override_number(q.stop)});
  auto d = source_->compile(o);
  Simulator sim(*d);
  const auto r = sim.run();
  if (!r.ok) return NAN;
  double largest = 0.0;
  for (double v : r.series(q.record)) largest = std::max(largest, std::abs(v));
  return largest;
}

double ParetoDesign::quantity(const DesignQuantity& q, const Eigen::VectorXd& x) const {
  switch (q.kind) {
    case QuantityKind::kFlutterSpeed: return flutter_speed(x);
    case QuantityKind::kGainNorm: return x.norm();
    case QuantityKind::kGainMargin:
    case QuantityKind::kPhaseMargin: {
      const auto it = std::find(quantities_.begin(), quantities_.end(), &q);
      if (it == quantities_.end()) throw RunError("ParetoDesign::quantity: a margin quantity not of this design's file");
      const auto& loops = *loops_[static_cast<std::size_t>(loop_of_[static_cast<std::size_t>(it - quantities_.begin())])];
      return margin(loops, q.kind == QuantityKind::kGainMargin, x);
    }
    case QuantityKind::kPeak: return peak(q, x);
  }
  return NAN;
}

ParetoEvaluation ParetoDesign::evaluate(const Eigen::VectorXd& x) const {
  ParetoEvaluation e;
  // Quantities shared between objectives and constraints are computed once.
  std::vector<double> cache(quantities_.size(), NAN);
  std::vector<char> done(quantities_.size(), 0);
  auto value = [&](std::size_t i) {
    const auto& q = *quantities_[i];
    for (std::size_t k = 0; k < i; ++k)
      if (done[k] && quantities_[k]->kind == q.kind && quantities_[k]->break_port == q.break_port && quantities_[k]->values == q.values &&
          quantities_[k]->record == q.record && quantities_[k]->stop == q.stop)
        return cache[k];
    done[i] = 1;
    return cache[i] = quantity(q, x);
  };
  for (std::size_t i = 0; i < file_.objectives.size(); ++i) e.objectives.push_back(value(i));
  for (std::size_t i = 0; i < file_.constraints.size(); ++i) {
    e.constraints.push_back(value(file_.objectives.size() + i));
    e.violation += file_.constraints[i].violation(e.constraints.back());
  }
  return e;
}

// ------------------------------------------------------------------ NSGA-II and the front

bool dominates(const ParetoEvaluation& a, const ParetoEvaluation& b, const std::vector<DesignQuantity>& objectives) {
  bool better = false;
  for (std::size_t i = 0; i < objectives.size(); ++i) {
    const double sa = objectives[i].maximize() ? -a.objectives[i] : a.objectives[i];
    const double sb = objectives[i].maximize() ? -b.objectives[i] : b.objectives[i];
    if (sa > sb) return false;
    if (sa < sb) better = true;
  }
  return better;
}

std::vector<ParetoPoint> non_dominated(const std::vector<ParetoPoint>& points, const std::vector<DesignQuantity>& objectives) {
  std::vector<ParetoPoint> front;
  for (std::size_t i = 0; i < points.size(); ++i) {
    const auto& p = points[i];
    if (!p.evaluation.feasible()) continue;
    if (!std::all_of(p.evaluation.objectives.begin(), p.evaluation.objectives.end(), [](double v) { return std::isfinite(v); })) continue;
    bool dominated = false, duplicate = false;
    for (std::size_t j = 0; j < points.size() && !dominated; ++j) {
      if (j == i || !points[j].evaluation.feasible()) continue;
      dominated = dominates(points[j].evaluation, p.evaluation, objectives);
    }
    for (const auto& f : front) duplicate |= f.evaluation.objectives == p.evaluation.objectives;
    if (!dominated && !duplicate) front.push_back(p);
  }
  std::stable_sort(front.begin(), front.end(), [](const ParetoPoint& a, const ParetoPoint& b) {
    return a.evaluation.objectives < b.evaluation.objectives;
  });
  return front;
}

ParetoResult pareto_front(const ParetoDesign& design, const MoOptions& options) {
  const auto started = std::chrono::steady_clock::now();
  if (options.population < 8 || options.population % 4 != 0)
    throw InputError(ErrorLocation{"", "", "--population"}, "NSGA-II needs a multiple of 4, at least 8, got " + std::to_string(options.population));
  if (options.generations < 1) throw InputError(ErrorLocation{"", "", "--generations"}, "expected at least 1 generation");
  const auto& objectives = design.objectives().objectives;
  MoProblem problem;
  for (const auto& t : design.objectives().tunable)
    for (int i = 0; i < t.width; ++i) problem.lower.push_back(t.lower), problem.upper.push_back(t.upper);
  problem.num_objectives = static_cast<int>(objectives.size());
  problem.objectives = [&](const std::vector<double>& x) {
    const ParetoEvaluation e = design.evaluate(Eigen::Map<const Eigen::VectorXd>(x.data(), static_cast<Eigen::Index>(x.size())));
    std::vector<double> f;
    for (std::size_t i = 0; i < objectives.size(); ++i) {
      const double v = e.objectives[i];
      f.push_back(std::isfinite(v) ? (objectives[i].maximize() ? -v : v) + kPenalty * e.violation : kFailedJ);
    }
    return f;
  };
  // A generation's points on map_points: the threads, and under mpirun the processes.
  problem.batch = [&](const std::vector<double>& xs, int count) {
    const std::size_t dim = problem.lower.size();
    PointMapOptions map_options;
    map_options.threads = options.threads;
    const auto results = map_points(
        static_cast<std::size_t>(count),
        [&](std::size_t i) {
          const std::vector<double> x(xs.begin() + static_cast<std::ptrdiff_t>(i * dim), xs.begin() + static_cast<std::ptrdiff_t>((i + 1) * dim));
          return PointResult{problem.objectives(x), true, ""};
        },
        map_options);
    std::vector<double> fs;
    fs.reserve(static_cast<std::size_t>(count) * objectives.size());
    for (const auto& r : results) {
      if (!r.ok) throw RunError("an objective evaluation failed: " + r.error);
      fs.insert(fs.end(), r.values.begin(), r.values.end());
    }
    return fs;
  };
  const MoOutcome outcome = run_nsga2(problem, options);
  std::vector<ParetoPoint> population;
  ParetoResult result;
  for (const auto& x : outcome.x) {
    ParetoPoint p;
    p.x = Eigen::Map<const Eigen::VectorXd>(x.data(), static_cast<Eigen::Index>(x.size()));
    p.evaluation = design.evaluate(p.x);
    result.feasible_in_population += p.evaluation.feasible();
    population.push_back(std::move(p));
  }
  result.population = static_cast<int>(population.size());
  result.front = non_dominated(population, objectives);
  result.evaluations = outcome.evaluations;
  result.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  return result;
}

int pick_point(const ParetoResult& result, const ObjectivesFile& objectives, const std::string& rule) {
  const ErrorLocation where{"", "", "--pick"};
  if (result.front.empty()) throw InputError(where, "the front is empty: no point of the final population meets the constraints of " + objectives.file);
  if (!rule.empty() && std::all_of(rule.begin(), rule.end(), [](char c) { return c >= '0' && c <= '9'; })) {
    const long i = std::stol(rule);
    if (i >= static_cast<long>(result.front.size()))
      throw InputError(where, "index " + rule + " of a front of " + std::to_string(result.front.size()) + " points (0 to " +
                                  std::to_string(result.front.size() - 1) + ")");
    return static_cast<int>(i);
  }
  const auto colon = rule.find(':');
  const std::string how = rule.substr(0, colon), name = colon == std::string::npos ? "" : rule.substr(colon + 1);
  std::vector<std::string> names;
  for (const auto& q : objectives.objectives) names.push_back(q.name);
  const auto it = std::find(names.begin(), names.end(), name);
  if ((how != "max" && how != "min") || it == names.end())
    throw InputError(where, "expected max:NAME, min:NAME (NAME an objective: " + [&] {
      std::string s;
      for (const auto& n : names) s += (s.empty() ? "" : ", ") + n;
      return s;
    }() + ") or an index in the front, got \"" + rule + "\"" + (it == names.end() && !name.empty() ? did_you_mean(name, names) : std::string()));
  const std::size_t k = static_cast<std::size_t>(it - names.begin());
  int best = 0;
  for (std::size_t i = 1; i < result.front.size(); ++i) {
    const double v = result.front[i].evaluation.objectives[k], b = result.front[static_cast<std::size_t>(best)].evaluation.objectives[k];
    if (how == "max" ? v > b : v < b) best = static_cast<int>(i);
  }
  return best;
}

void write_parameters(const std::filesystem::path& path, const std::vector<TunableParameter>& tunable, const Eigen::VectorXd& x) {
  nlohmann::ordered_json doc = read_json_file(path);
  int k = 0;
  for (const auto& t : tunable) {
    bool found = false;
    if (doc.contains("blocks") && doc["blocks"].is_array())
      for (auto& b : doc["blocks"]) {
        if (b.value("id", "") != t.block) continue;
        if (t.is_list) b["params"][t.param] = std::vector<double>(x.data() + k, x.data() + k + t.width);
        else b["params"][t.param] = x[k];
        found = true;
      }
    if (!found) throw InputError(ErrorLocation{path.string(), t.block, "--write-gains"}, "no block with this id in the file (for " + t.path + ")");
    k += t.width;
  }
  write_file_atomically(path, doc.dump(2) + "\n");
}

}  // namespace aeroblocks::analysis
