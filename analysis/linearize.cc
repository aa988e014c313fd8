#include "analysis/linearize.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "runtime/core/errors.h"
#include "runtime/core/params.h"

namespace aeroblocks::analysis {

namespace {

std::string element_name(const std::string& base, int width, int i) {
  return width == 1 ? base : base + "[" + std::to_string(i) + "]";
}

nlohmann::ordered_json matrix_json(const Eigen::MatrixXd& m) {
  nlohmann::ordered_json rows = nlohmann::ordered_json::array();
  for (Eigen::Index r = 0; r < m.rows(); ++r) {
    nlohmann::ordered_json row = nlohmann::ordered_json::array();
    for (Eigen::Index c = 0; c < m.cols(); ++c) row.push_back(m(r, c));
    rows.push_back(row);
  }
  return rows;
}

}  // namespace

std::vector<std::string> state_names(const CompiledDiagram& diagram) {
  std::vector<std::string> names(static_cast<std::size_t>(diagram.nx));
  for (const auto& cb : diagram.blocks)
    for (int i = 0; i < cb.nx; ++i) names[static_cast<std::size_t>(cb.x_offset + i)] = cb.id + ".x[" + std::to_string(i) + "]";
  return names;
}

Linearizer::Linearizer(std::unique_ptr<CompiledDiagram> diagram, LinearizeOptions options)
    : diagram_(std::move(diagram)), options_(std::move(options)) {
  if (!(options_.relative_step > 0) || !(options_.relative_step < 1))
    throw InputError(ErrorLocation{diagram_->spec.file, "", "relative_step"}, "expected a step in (0, 1)");
  std::vector<int> input_blocks;
  for (const auto& text : options_.inputs) {
    Port p = find_port(text, true);
    auto& cb = diagram_->blocks[static_cast<std::size_t>(p.block)];
    // The source is replaced by an external signal: as a constant-rate block it is not
    // re-evaluated by outputs_continuous, so the value written into its signal stays.
    cb.kind = RateKind::kConstant;
    input_blocks.push_back(p.block);
    nu_ += p.width;
    inputs_.push_back(p);
  }
  for (const auto& text : options_.outputs) {
    Port p = find_port(text, false);
    ny_ += p.width;
    outputs_.push_back(p);
  }
  std::vector<std::string> feeding;
  for (std::size_t b = 0; b < diagram_->blocks.size(); ++b) {
    const auto& cb = diagram_->blocks[b];
    if (cb.kind != RateKind::kDiscrete || !cb.feeds_continuous) continue;
    if (std::find(input_blocks.begin(), input_blocks.end(), static_cast<int>(b)) != input_blocks.end()) continue;
    feeding.push_back(cb.id);
  }
  if (!feeding.empty() && options_.discrete == DiscretePolicy::kRefuse) {
    std::string list;
    for (const auto& id : feeding) list += (list.empty() ? "'" : ", '") + id + "'";
    throw InputError(ErrorLocation{diagram_->spec.file, feeding.front(), "sample_time"},
                     "discrete block" + std::string(feeding.size() > 1 ? "s " : " ") + list +
                         " feed the continuous part: a sampled-data loop has no continuous-time state "
                         "matrix. Hold their outputs at their initial values (--discrete hold; the loop is "
                         "then open there) or remove their sample_time to linearize the continuous equivalent");
  }
  held_ = feeding;
  for (const auto& p : outputs_) {
    const auto& cb = diagram_->blocks[static_cast<std::size_t>(p.block)];
    if (cb.kind == RateKind::kDiscrete && options_.discrete == DiscretePolicy::kRefuse)
      throw InputError(ErrorLocation{diagram_->spec.file, cb.id, "--output"},
                       "output " + p.name + " is a discrete signal; it has no continuous-time linearization");
  }
  context_ = std::make_unique<DiagramContext>(*diagram_);
}

Linearizer::~Linearizer() = default;

Linearizer::Port Linearizer::find_port(const std::string& text, bool as_input) const {
  const std::string field = as_input ? "--input" : "--output";
  const auto dot = text.find('.');
  if (dot == std::string::npos || dot == 0 || dot + 1 == text.size())
    throw InputError(ErrorLocation{diagram_->spec.file, "", field}, "expected BLOCK.PORT, got \"" + text + "\"");
  const std::string id = text.substr(0, dot), port = text.substr(dot + 1);
  const int b = diagram_->find_block(id);
  if (b < 0) {
    std::vector<std::string> ids;
    for (const auto& cb : diagram_->blocks) ids.push_back(cb.id);
    throw InputError(ErrorLocation{diagram_->spec.file, id, field}, "no block '" + id + "'" + did_you_mean(id, ids));
  }
  const auto& cb = diagram_->blocks[static_cast<std::size_t>(b)];
  const int o = cb.block->output_index(port);
  if (o < 0) {
    std::vector<std::string> ports;
    for (const auto& d : cb.block->outputs_decl()) ports.push_back(d.name);
    throw InputError(ErrorLocation{diagram_->spec.file, id, field},
                     "no output port '" + port + "'" + did_you_mean(port, ports));
  }
  if (as_input && (!cb.block->inputs().empty() || cb.nx > 0 || cb.nxd > 0))
    throw InputError(ErrorLocation{diagram_->spec.file, id, field},
                     "an input must be the output of a source block (no inputs, no state); '" + id + "' is a " +
                         cb.block->type());
  Port p;
  p.name = text;
  p.block = b;
  p.signal = cb.output_signal[static_cast<std::size_t>(o)];
  p.width = cb.output_width[static_cast<std::size_t>(o)];
  return p;
}

void Linearizer::evaluate(const Eigen::VectorXd& x, const Eigen::VectorXd& u, Eigen::VectorXd& xdot,
                          Eigen::VectorXd* y) {
  auto& ctx = *context_;
  int k = 0;
  for (const auto& p : inputs_)
    for (int i = 0; i < p.width; ++i) ctx.signals[static_cast<std::size_t>(p.signal + i)] = u[k++];
  const double t0 = diagram_->spec.time.start;
  ctx.outputs_continuous(t0, x.data());
  xdot.resize(diagram_->nx);
  if (diagram_->nx > 0) ctx.derivatives(t0, x.data(), xdot.data());
  if (y) {
    y->resize(ny_);
    k = 0;
    for (const auto& p : outputs_)
      for (int i = 0; i < p.width; ++i) (*y)[k++] = ctx.signals[static_cast<std::size_t>(p.signal + i)];
  }
}

Eigen::MatrixXd Linearizer::jacobian_x(const Eigen::VectorXd& x, const Eigen::VectorXd& u) {
  const int n = diagram_->nx;
  Eigen::MatrixXd A(n, n);
  Eigen::VectorXd plus, minus;
  for (int j = 0; j < n; ++j) {
    const double h = options_.relative_step * std::max(std::abs(x[j]), 1.0);
    Eigen::VectorXd xp = x, xm = x;
    xp[j] += h;
    xm[j] -= h;
    evaluate(xp, u, plus, nullptr);
    evaluate(xm, u, minus, nullptr);
    A.col(j) = (plus - minus) / (xp[j] - xm[j]);
  }
  return A;
}

void Linearizer::find_equilibrium() {
  Eigen::VectorXd x = x0_, f;
  auto& ctx = *context_;
  const double t0 = diagram_->spec.time.start;
  for (int round = 0; round < 4; ++round) {
    evaluate(x, u0_, f, nullptr);
    const double f0 = f.lpNorm<Eigen::Infinity>();
    bool converged = f0 == 0.0;
    for (int iteration = 0; iteration < 30 && !converged; ++iteration) {
      const Eigen::MatrixXd J = jacobian_x(x, u0_);
      x += J.completeOrthogonalDecomposition().solve(-f);
      evaluate(x, u0_, f, nullptr);
      converged = f.lpNorm<Eigen::Infinity>() <= 1e-9 * f0;
    }
    if (!converged || !x.allFinite()) {
      std::ostringstream msg;
      msg << diagram_->spec.file << ": no equilibrium near the initial state (|dx/dt| = "
          << f.lpNorm<Eigen::Infinity>() << " after Newton iterations from " << f0
          << "); linearize about the initial state instead";
      throw RunError(msg.str());
    }
    // Let the blocks choose their modes at the equilibrium; if one changes, the frozen
    // right-hand side was the wrong one: solve again with the new modes.
    const std::vector<int> before = ctx.modes;
    ctx.outputs_all(t0, x.data());
    if (ctx.modes == before) break;
  }
  x0_ = x;
  std::copy(x.data(), x.data() + x.size(), ctx.x.begin());
}

void Linearizer::prepare_operating_point() {
  if (prepared_) return;
  auto& ctx = *context_;
  const double t0 = diagram_->spec.time.start;
  ctx.set_initial_state();
  ctx.outputs_all(t0, ctx.x.data());  // initialization: every block's outputs, modes from values
  x0_ = Eigen::Map<const Eigen::VectorXd>(ctx.x.data(), diagram_->nx);
  u0_.resize(nu_);
  int k = 0;
  for (const auto& p : inputs_)
    for (int i = 0; i < p.width; ++i) u0_[k++] = ctx.signals[static_cast<std::size_t>(p.signal + i)];
  if (options_.about == OperatingPoint::kEquilibrium) find_equilibrium();
  prepared_ = true;
}

Eigen::MatrixXd Linearizer::state_matrix() {
  prepare_operating_point();
  return jacobian_x(x0_, u0_);
}

LinearModel Linearizer::linearize() {
  prepare_operating_point();
  const int n = diagram_->nx;
  LinearModel m;
  m.file = diagram_->spec.file;
  m.t0 = diagram_->spec.time.start;
  m.about = options_.about == OperatingPoint::kEquilibrium ? "equilibrium" : "initial state";
  m.held_discrete = held_;
  m.state_names = state_names(*diagram_);
  for (const auto& p : inputs_)
    for (int i = 0; i < p.width; ++i) m.input_names.push_back(element_name(p.name, p.width, i));
  for (const auto& p : outputs_)
    for (int i = 0; i < p.width; ++i) m.output_names.push_back(element_name(p.name, p.width, i));
  m.x0 = x0_;
  m.u0 = u0_;
  Eigen::VectorXd xdot;
  m.y0.resize(ny_);
  evaluate(x0_, u0_, xdot, &m.y0);

  // Recorded signals ride along as extra outputs: a record whose row of C is a unit vector
  // names that state ("theta" for wing.x[1]).
  std::vector<std::pair<int, std::string>> recorded;  // signal offset, name
  for (const auto& r : diagram_->records)
    for (int i = 0; i < r.width; ++i)
      if (static_cast<std::size_t>(i) < r.names.size()) recorded.emplace_back(r.signal + i, r.names[static_cast<std::size_t>(i)]);
  const int nr = static_cast<int>(recorded.size());
  auto records_now = [&] {
    Eigen::VectorXd v(nr);
    for (int i = 0; i < nr; ++i) v[i] = context_->signals[static_cast<std::size_t>(recorded[static_cast<std::size_t>(i)].first)];
    return v;
  };

  m.A.resize(n, n);
  m.C.resize(ny_, n);
  Eigen::MatrixXd R(nr, n);
  Eigen::VectorXd fp, fm, yp, ym;
  for (int j = 0; j < n; ++j) {
    const double h = options_.relative_step * std::max(std::abs(x0_[j]), 1.0);
    Eigen::VectorXd xp = x0_, xm = x0_;
    xp[j] += h;
    xm[j] -= h;
    const double span = xp[j] - xm[j];
    evaluate(xp, u0_, fp, &yp);
    const Eigen::VectorXd rp = records_now();
    evaluate(xm, u0_, fm, &ym);
    const Eigen::VectorXd rm = records_now();
    m.A.col(j) = (fp - fm) / span;
    m.C.col(j) = (yp - ym) / span;
    R.col(j) = (rp - rm) / span;
  }
  m.B.resize(n, nu_);
  m.D.resize(ny_, nu_);
  for (int j = 0; j < nu_; ++j) {
    const double h = options_.relative_step * std::max(std::abs(u0_[j]), 1.0);
    Eigen::VectorXd up = u0_, um = u0_;
    up[j] += h;
    um[j] -= h;
    const double span = up[j] - um[j];
    evaluate(x0_, up, fp, &yp);
    evaluate(x0_, um, fm, &ym);
    m.B.col(j) = (fp - fm) / span;
    m.D.col(j) = (yp - ym) / span;
  }
  evaluate(x0_, u0_, xdot, nullptr);  // leave the signals at the operating point

  m.state_labels.assign(static_cast<std::size_t>(n), "");
  for (int r = 0; r < nr; ++r) {
    Eigen::Index j = 0;
    R.row(r).cwiseAbs().maxCoeff(&j);
    const double rest = (R.row(r).cwiseAbs().sum() - std::abs(R(r, j)));
    if (std::abs(R(r, j) - 1.0) < 1e-8 && rest < 1e-8 && m.state_labels[static_cast<std::size_t>(j)].empty())
      m.state_labels[static_cast<std::size_t>(j)] = recorded[static_cast<std::size_t>(r)].second;
  }
  return m;
}

LinearModel linearize(DiagramSpec spec, const LinearizeOptions& options) {
  Linearizer lin(compile_diagram(std::move(spec)), options);
  return lin.linearize();
}

nlohmann::ordered_json LinearModel::to_json() const {
  nlohmann::ordered_json j;
  j["format"] = "aeroblocks-linear/1";
  j["file"] = file;
  j["about"] = about;
  j["t0"] = t0;
  j["note"] = "dx/dt = A dx + B du, dy = C dx + D du about (x0, u0); continuous states only, modes frozen, "
              "central finite differences";
  if (!held_discrete.empty()) j["held_discrete_blocks"] = held_discrete;
  nlohmann::ordered_json states = nlohmann::ordered_json::array();
  for (std::size_t i = 0; i < state_names.size(); ++i) {
    nlohmann::ordered_json s;
    s["name"] = state_names[i];
    if (i < state_labels.size() && !state_labels[i].empty()) s["label"] = state_labels[i];
    s["x0"] = x0[static_cast<Eigen::Index>(i)];
    states.push_back(s);
  }
  j["states"] = states;
  nlohmann::ordered_json in = nlohmann::ordered_json::array(), out = nlohmann::ordered_json::array();
  for (std::size_t i = 0; i < input_names.size(); ++i) in.push_back({{"name", input_names[i]}, {"u0", u0[static_cast<Eigen::Index>(i)]}});
  for (std::size_t i = 0; i < output_names.size(); ++i) out.push_back({{"name", output_names[i]}, {"y0", y0[static_cast<Eigen::Index>(i)]}});
  j["inputs"] = in;
  j["outputs"] = out;
  j["A"] = matrix_json(A);
  j["B"] = matrix_json(B);
  j["C"] = matrix_json(C);
  j["D"] = matrix_json(D);
  nlohmann::ordered_json eig = nlohmann::ordered_json::array();
  if (A.rows() > 0) {
    Eigen::EigenSolver<Eigen::MatrixXd> es(A, false);
    std::vector<std::complex<double>> v(es.eigenvalues().begin(), es.eigenvalues().end());
    std::sort(v.begin(), v.end(), [](auto a, auto b) { return a.imag() != b.imag() ? a.imag() > b.imag() : a.real() > b.real(); });
    for (const auto& e : v) eig.push_back({{"re", e.real()}, {"im", e.imag()}});
  }
  j["eigenvalues"] = eig;
  return j;
}

}  // namespace aeroblocks::analysis
