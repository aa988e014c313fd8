#include "analysis/loop.h"

#include <algorithm>
#include <cmath>

#include "analysis/modes.h"
#include "runtime/core/errors.h"
#include "runtime/core/params.h"

namespace aeroblocks::analysis {

namespace {

using Complex = std::complex<double>;
constexpr const char* kInjection = "loop_break_injection";

// The margin quantities at w.
double magnitude_minus_one(const Complex& L) { return std::abs(L) - 1.0; }

// A sign change of f on [a, b] (f(a), f(b) of opposite signs) located to
// relative_tolerance by regula falsi with the Illinois modification (superlinear, and the
// bracket always shrinks: the retained end's value is halved when it is kept twice).
template <class F>
double bisect(F f, double a, double b, double relative_tolerance) {
  double fa = f(a), fb = f(b);
  int kept = 0;  // -1: a was kept last time, +1: b
  for (int i = 0; i < 200 && b - a > relative_tolerance * b; ++i) {
    double c = (a * fb - b * fa) / (fb - fa);
    if (!(c > a && c < b)) c = 0.5 * (a + b);
    const double fc = f(c);
    if (fc == 0.0) return c;
    if ((fc < 0) == (fa < 0)) {
      a = c, fa = fc;
      if (kept == +1) fb *= 0.5;
      kept = +1;
    } else {
      b = c, fb = fc;
      if (kept == -1) fa *= 0.5;
      kept = -1;
    }
  }
  return 0.5 * (a + b);
}

// Channels `keep` of a square loop model left broken, the others closed (u_j = y_j):
// u_o = (I - D_oo)^-1 (C_o x + D_ok u_k).
LinearModel keep_channels(const LinearModel& m, const std::vector<int>& keep) {
  const int n = static_cast<int>(m.D.rows());
  std::vector<int> others;
  for (int j = 0; j < n; ++j)
    if (std::find(keep.begin(), keep.end(), j) == keep.end()) others.push_back(j);
  auto rows = [](const Eigen::MatrixXd& X, const std::vector<int>& idx) {
    Eigen::MatrixXd R(static_cast<Eigen::Index>(idx.size()), X.cols());
    for (std::size_t i = 0; i < idx.size(); ++i) R.row(static_cast<Eigen::Index>(i)) = X.row(idx[i]);
    return R;
  };
  auto cols = [](const Eigen::MatrixXd& X, const std::vector<int>& idx) {
    Eigen::MatrixXd R(X.rows(), static_cast<Eigen::Index>(idx.size()));
    for (std::size_t i = 0; i < idx.size(); ++i) R.col(static_cast<Eigen::Index>(i)) = X.col(idx[i]);
    return R;
  };
  LinearModel r = m;
  const Eigen::MatrixXd Bk = cols(m.B, keep), Ck = rows(m.C, keep), Dkk = cols(rows(m.D, keep), keep);
  if (others.empty()) {
    r.B = Bk, r.C = Ck, r.D = Dkk;
  } else {
    const Eigen::MatrixXd Bo = cols(m.B, others), Co = rows(m.C, others);
    const Eigen::MatrixXd Doo = cols(rows(m.D, others), others), Dok = cols(rows(m.D, others), keep), Dko = cols(rows(m.D, keep), others);
    const Eigen::MatrixXd M = (Eigen::MatrixXd::Identity(Doo.rows(), Doo.cols()) - Doo).inverse();
    r.A = m.A + Bo * M * Co;
    r.B = Bk + Bo * M * Dok;
    r.C = Ck + Dko * M * Co;
    r.D = Dkk + Dko * M * Dok;
  }
  r.input_names.clear(), r.output_names.clear();
  for (int k : keep) {
    if (k < static_cast<int>(m.input_names.size())) r.input_names.push_back(m.input_names[static_cast<std::size_t>(k)]);
    if (k < static_cast<int>(m.output_names.size())) r.output_names.push_back(m.output_names[static_cast<std::size_t>(k)]);
  }
  return r;
}

// Whether channel i's output depends on its input at any frequency (D, or C A^k B).
bool depends_on_injection(const LinearModel& m, int i) {
  if (std::abs(m.D(i, i)) > 0.0) return true;
  if (m.A.rows() == 0) return false;
  Eigen::MatrixXd power = m.B.col(i);
  for (Eigen::Index k = 0; k < m.A.rows(); ++k) {
    if (std::abs((m.C.row(i) * power)(0)) > 1e-12 * std::max(1.0, m.C.cwiseAbs().maxCoeff() * power.cwiseAbs().maxCoeff())) return true;
    power = m.A * power;
  }
  return false;
}

// The log-spaced grid: two decades below the slowest non-zero root to two above the fastest
// (or to just below Nyquist).
void frequency_range(const LinearModel& m, double& lo, double& hi) {
  const double T = m.sample_period;
  if (!(lo > 0) || !(hi > lo)) {
    double slow = INFINITY, fast = 0.0;
    for (const Complex& s : ordered_eigenvalues(m.A, T)) {
      const double a = std::abs(s);
      if (a > 1e-9) slow = std::min(slow, a), fast = std::max(fast, a);
    }
    if (!std::isfinite(slow)) slow = 1.0, fast = 1.0;
    if (!(lo > 0)) lo = 1e-2 * slow;
    if (!(hi > lo)) hi = T > 0 ? M_PI / T * (1.0 - 1e-9) : 1e2 * fast;
  }
  if (T > 0) hi = std::min(hi, M_PI / T * (1.0 - 1e-9));
}

}  // namespace

LinearModel close_other_channels(const LinearModel& model, int keep) { return keep_channels(model, {keep}); }

Complex loop_response(const LinearModel& m, int element, double w) {
  const Eigen::Index n = m.A.rows();
  const Complex s = m.sample_period > 0 ? std::exp(Complex(0.0, w * m.sample_period)) : Complex(0.0, w);
  Eigen::MatrixXcd M = -m.A.cast<Complex>();
  M.diagonal().array() += s;
  const Eigen::VectorXcd b = m.B.col(element).cast<Complex>();
  Complex T = m.D(element, element);
  if (n > 0) T += (m.C.row(element).cast<Complex>() * M.partialPivLu().solve(b))(0);
  return -T;
}

LoopAnalysis::LoopAnalysis(std::shared_ptr<const DiagramSource> source, LoopOptions options)
    : source_(std::move(source)), options_(std::move(options)) {
  const std::string& text = options_.break_port;
  const std::string file = source_->file();
  const auto dot = text.find('.');
  if (dot == std::string::npos || dot == 0 || dot + 1 == text.size())
    throw InputError(ErrorLocation{file, "", "--break"}, "expected BLOCK.PORT or BLOCK.PORT[i], got \"" + text + "\"");
  block_ = text.substr(0, dot);
  port_ = text.substr(dot + 1);
  const auto bracket = port_.find('[');
  if (bracket != std::string::npos) {
    const auto close = port_.find(']', bracket);
    try {
      element_ = std::stoi(port_.substr(bracket + 1, close - bracket - 1));
    } catch (...) {
      element_ = -1;
    }
    if (close == std::string::npos || element_ < 0)
      throw InputError(ErrorLocation{file, block_, "--break"}, "expected BLOCK.PORT[i] with i >= 0, got \"" + text + "\"");
    port_ = port_.substr(0, bracket);
  }
  check_port();
}

void LoopAnalysis::check_port() {
  const std::string file = source_->file();
  // The port's width, and that it exists, from the diagram as it is.
  const auto closed = source_->compile(options_.overrides);
  const int b = closed->find_block(block_);
  if (b < 0) {
    std::vector<std::string> ids;
    for (const auto& cb : closed->blocks) ids.push_back(cb.id);
    throw InputError(ErrorLocation{file, block_, "--break"}, "no block '" + block_ + "'" + did_you_mean(block_, ids));
  }
  const auto& cb = closed->blocks[static_cast<std::size_t>(b)];
  const int out = cb.block->output_index(port_);
  if (out < 0) {
    std::vector<std::string> ports;
    for (const auto& d : cb.block->outputs_decl()) ports.push_back(d.name);
    throw InputError(ErrorLocation{file, block_, "--break"}, "no output port '" + port_ + "'" + did_you_mean(port_, ports));
  }
  width_ = cb.output_width[static_cast<std::size_t>(out)];
  if (element_ >= width_)
    throw InputError(ErrorLocation{file, block_, "--break"},
                     "element " + std::to_string(element_) + " of " + block_ + "." + port_ + ", which has " +
                         std::to_string(width_) + " element" + (width_ == 1 ? "" : "s"));
}

LinearModel LoopAnalysis::model(const std::vector<Override>& extra, bool require_loop) const {
  std::vector<Override> o = options_.overrides;
  o.insert(o.end(), extra.begin(), extra.end());
  const std::string file = source_->file();
  const int width = width_;
  // Open the loop: whatever read the port now reads the injection.
  DiagramSpec spec = source_->spec(o);
  int rewired = 0;
  for (auto& link : spec.links)
    if (link.from.block == block_ && link.from.port == port_) {
      link.from = PortRef{kInjection, "y"};
      ++rewired;
    }
  if (rewired == 0)
    throw InputError(ErrorLocation{file, block_, "--break"},
                     block_ + "." + port_ + " is not in a loop: no block reads it");
  BlockSpec injection;
  injection.id = kInjection;
  injection.type = "source.constant";
  injection.params = {{"value", width == 1 ? nlohmann::json(0.0) : nlohmann::json(std::vector<double>(static_cast<std::size_t>(width), 0.0))}};
  // Continuous rate, so that stateless blocks it drives inherit a rate that the linearizer
  // re-evaluates (a constant source would make a sum behind it constant too).
  injection.sample_time = SampleTime::continuous();
  spec.blocks.push_back(injection);
  LinearizeOptions lin = options_.linearize;
  lin.inputs = {std::string(kInjection) + ".y"};
  lin.outputs = {block_ + "." + port_};
  LinearModel m = keep_channels(linearize(std::move(spec), lin), {element_});
  if (!require_loop) return m;
  // Not in a loop: the port does not depend on the injection at any frequency.
  if (!depends_on_injection(m, 0))
    throw InputError(ErrorLocation{file, block_, "--break"},
                     block_ + "." + port_ + " is not in a loop: with the link opened, nothing that reaches it depends on it");
  return m;
}

LoopResult LoopAnalysis::run(const std::vector<Override>& extra) const {
  LoopGrid grid;
  grid.points = options_.points;
  grid.w_min = options_.w_min;
  grid.w_max = options_.w_max;
  LoopResult r = loop_margins(model(extra), 0, grid);
  r.file = source_->file();
  r.port = options_.break_port;
  return r;
}

LoopResult loop_margins(const LinearModel& m, int element, const LoopGrid& grid) {
  LoopResult r;
  r.sample_period = m.sample_period;
  const double T = m.sample_period;
  // The grid: two decades below the slowest non-zero mode to two above the fastest (or to
  // just below Nyquist).
  double lo = grid.w_min, hi = grid.w_max;
  frequency_range(m, lo, hi);
  const int n = std::max(grid.points, 16);
  // On the grid, A is reduced once to upper Hessenberg form H = Q^T A Q, so that each
  // frequency is a solve of (sI - H) x = Q^T b in O(n^2) (elimination between neighbouring
  // rows only) instead of an LU in O(n^3); exact, unlike a modal form, for defective A (the
  // shift register of a pure delay).
  const Eigen::Index ns = m.A.rows();
  Eigen::MatrixXd H;
  Eigen::VectorXd bq;
  Eigen::RowVectorXd cq;
  if (ns > 0) {
    Eigen::HessenbergDecomposition<Eigen::MatrixXd> hess(m.A);
    H = hess.matrixH();
    const Eigen::MatrixXd Q = hess.matrixQ();
    bq = Q.transpose() * m.B.col(element);
    cq = m.C.row(element) * Q;
  }
  const double feedthrough = m.D(element, element);
  Eigen::MatrixXcd work(ns, ns);
  Eigen::VectorXcd x(ns);
  auto hessenberg_response = [&](double w) {
    const Complex s = T > 0 ? std::exp(Complex(0.0, w * T)) : Complex(0.0, w);
    Complex sum = feedthrough;
    if (ns == 0) return -sum;
    work = -H.cast<Complex>();
    work.diagonal().array() += s;
    x = bq.cast<Complex>();
    for (Eigen::Index k = 0; k + 1 < ns; ++k) {
      if (std::norm(work(k + 1, k)) > std::norm(work(k, k))) {  // |.|^2: no hypot
        work.row(k).swap(work.row(k + 1));
        std::swap(x[k], x[k + 1]);
      }
      if (work(k + 1, k) == Complex(0.0)) continue;
      const Complex f = work(k + 1, k) / work(k, k);
      work.row(k + 1).tail(ns - k) -= f * work.row(k).tail(ns - k);
      x[k + 1] -= f * x[k];
    }
    for (Eigen::Index k = ns - 1; k >= 0; --k) {
      Complex v = x[k];
      for (Eigen::Index j = k + 1; j < ns; ++j) v -= work(k, j) * x[j];
      x[k] = v / work(k, k);
    }
    for (Eigen::Index k = 0; k < ns; ++k) sum += cq[k] * x[k];
    return -sum;
  };
  for (int i = 0; i < n; ++i) {
    r.w.push_back(lo * std::pow(hi / lo, static_cast<double>(i) / (n - 1)));
    r.L.push_back(hessenberg_response(r.w.back()));
  }
  // The margins themselves from the direct solve.
  auto L = [&](double w) { return loop_response(m, element, w); };
  for (int i = 0; i + 1 < n; ++i) {
    const double wa = r.w[i], wb = r.w[i + 1];
    const Complex La = r.L[i], Lb = r.L[i + 1];
    // Gain crossover |L| = 1: the phase margin there.
    if ((std::norm(La) < 1.0) != (std::norm(Lb) < 1.0)) {  // |L| = 1 crossed (|L|^2: no hypot)
      const double w = bisect([&](double v) { return magnitude_minus_one(L(v)); }, wa, wb, grid.relative_tolerance);
      double pm = 180.0 + std::arg(L(w)) * 180.0 / M_PI;
      if (pm > 180.0) pm -= 360.0;
      r.phase_crossings.push_back({true, pm, w});
    }
    // Phase crossover arg L = -180 deg: Im L changes sign with Re L < 0.
    if ((La.imag() < 0) != (Lb.imag() < 0) && La.real() + Lb.real() < 0) {
      const double w = bisect([&](double v) { return L(v).imag(); }, wa, wb, grid.relative_tolerance);
      const Complex at = L(w);
      // |L| below 1e-10 (a margin above 200 dB) is the round-off sign of L near a zero (Tustin's
      // at z = -1, the Nyquist frequency), not a crossover.
      if (at.real() < 0 && std::abs(at) > 1e-10) r.gain_crossings.push_back({true, -20.0 * std::log10(std::abs(at)), w});
    }
  }
  auto smallest = [](const std::vector<Margin>& all) {
    Margin best;
    for (const auto& m : all)
      if (!best.exists || std::abs(m.value) < std::abs(best.value) - 1e-9) best = m;
    return best;
  };
  r.gain = smallest(r.gain_crossings);
  r.phase = smallest(r.phase_crossings);
  return r;
}

// ------------------------------------------------------------------ several channels

double MultiLoopResult::guaranteed_gain_low_db() const { return -20.0 * std::log10(1.0 + smallest); }
double MultiLoopResult::guaranteed_gain_high_db() const { return smallest >= 1.0 ? INFINITY : -20.0 * std::log10(1.0 - smallest); }
double MultiLoopResult::guaranteed_phase_deg() const { return 2.0 * std::asin(std::min(1.0, smallest / 2.0)) * 180.0 / M_PI; }

MultiLoopAnalysis::MultiLoopAnalysis(std::shared_ptr<const DiagramSource> source, std::vector<std::string> ports, LoopOptions options)
    : source_(std::move(source)), options_(std::move(options)) {
  const std::string file = source_->file();
  for (const auto& text : ports) {
    // One LoopAnalysis per spec checks its syntax, block, port and element.
    LoopOptions one = options_;
    one.break_port = text;
    const LoopAnalysis single(source_, one);
    const auto dot = text.find('.');
    std::string block = text.substr(0, dot), port = text.substr(dot + 1);
    int element = -1;
    if (const auto bracket = port.find('['); bracket != std::string::npos) {
      element = std::stoi(port.substr(bracket + 1));
      port = port.substr(0, bracket);
    }
    int index = -1;
    for (std::size_t k = 0; k < ports_.size(); ++k)
      if (ports_[k].block == block && ports_[k].port == port) index = static_cast<int>(k);
    if (index < 0) {
      const auto closed = source_->compile(options_.overrides);
      const auto& cb = closed->blocks[static_cast<std::size_t>(closed->find_block(block))];
      ports_.push_back({block, port, cb.output_width[static_cast<std::size_t>(cb.block->output_index(port))]});
      index = static_cast<int>(ports_.size()) - 1;
    }
    const int width = ports_[static_cast<std::size_t>(index)].width;
    for (int e = element < 0 ? 0 : element; e < (element < 0 ? width : element + 1); ++e) {
      const std::string name = block + "." + port + (width > 1 ? "[" + std::to_string(e) + "]" : "");
      if (std::find(channels_.begin(), channels_.end(), name) != channels_.end())
        throw InputError(ErrorLocation{file, block, "--break"}, name + " is given twice");
      selected_.emplace_back(index, e);
      channels_.push_back(name);
    }
  }
  if (channels_.size() < 2) throw InputError(ErrorLocation{file, "", "--break"}, "a multivariable loop needs at least two channels");
}

LinearModel MultiLoopAnalysis::model(const std::vector<Override>& extra) const {
  std::vector<Override> o = options_.overrides;
  o.insert(o.end(), extra.begin(), extra.end());
  DiagramSpec spec = source_->spec(o);
  LinearizeOptions lin = options_.linearize;
  lin.inputs.clear(), lin.outputs.clear();
  std::vector<int> offset;  // of each port's elements in the linearized inputs/outputs
  int total = 0;
  for (std::size_t k = 0; k < ports_.size(); ++k) {
    const auto& p = ports_[k];
    const std::string id = std::string(kInjection) + "_" + std::to_string(k);
    int rewired = 0;
    for (auto& link : spec.links)
      if (link.from.block == p.block && link.from.port == p.port) link.from = PortRef{id, "y"}, ++rewired;
    if (rewired == 0)
      throw InputError(ErrorLocation{source_->file(), p.block, "--break"}, p.block + "." + p.port + " is not in a loop: no block reads it");
    BlockSpec injection;
    injection.id = id;
    injection.type = "source.constant";
    injection.params = {{"value", p.width == 1 ? nlohmann::json(0.0) : nlohmann::json(std::vector<double>(static_cast<std::size_t>(p.width), 0.0))}};
    injection.sample_time = SampleTime::continuous();
    spec.blocks.push_back(injection);
    lin.inputs.push_back(id + ".y");
    lin.outputs.push_back(p.block + "." + p.port);
    offset.push_back(total);
    total += p.width;
  }
  std::vector<int> keep;
  for (const auto& [port, element] : selected_) keep.push_back(offset[static_cast<std::size_t>(port)] + element);
  LinearModel m = keep_channels(linearize(std::move(spec), lin), keep);
  for (std::size_t c = 0; c < channels_.size(); ++c)
    if (!depends_on_injection(m, static_cast<int>(c)))
      throw InputError(ErrorLocation{source_->file(), ports_[static_cast<std::size_t>(selected_[c].first)].block, "--break"},
                       channels_[c] + " is not in a loop: with the links opened, nothing that reaches it depends on it");
  return m;
}

MultiLoopResult MultiLoopAnalysis::run(const std::vector<Override>& extra) const {
  const LinearModel m = model(extra);
  MultiLoopResult r;
  r.file = source_->file();
  r.channels = channels_;
  r.sample_period = m.sample_period;
  LoopGrid grid;
  grid.points = options_.points;
  grid.w_min = options_.w_min, grid.w_max = options_.w_max;
  frequency_range(m, grid.w_min, grid.w_max);
  for (std::size_t c = 0; c < channels_.size(); ++c) {
    LoopResult one = loop_margins(keep_channels(m, {static_cast<int>(c)}), 0, grid);
    one.file = r.file;
    one.port = channels_[c];
    r.each.push_back(std::move(one));
  }
  const Eigen::Index n = m.A.rows(), k = static_cast<Eigen::Index>(channels_.size());
  const double T = m.sample_period;
  const int points = std::max(grid.points, 16);
  r.smallest = INFINITY;
  for (int i = 0; i < points; ++i) {
    const double w = grid.w_min * std::pow(grid.w_max / grid.w_min, static_cast<double>(i) / (points - 1));
    const Complex s = T > 0 ? std::exp(Complex(0.0, w * T)) : Complex(0.0, w);
    Eigen::MatrixXcd Tw = m.D.cast<Complex>();
    if (n > 0) {
      Eigen::MatrixXcd M = -m.A.cast<Complex>();
      M.diagonal().array() += s;
      Tw += m.C.cast<Complex>() * M.partialPivLu().solve(m.B.cast<Complex>());
    }
    const Eigen::MatrixXcd return_difference = Eigen::MatrixXcd::Identity(k, k) - Tw;  // I + L, L = -T
    const Eigen::VectorXd sv = Eigen::JacobiSVD<Eigen::MatrixXcd>(return_difference).singularValues();
    r.w.push_back(w);
    r.sigma_max.push_back(sv[0]);
    r.sigma_min.push_back(sv[k - 1]);
    if (sv[k - 1] < r.smallest) r.smallest = sv[k - 1], r.smallest_w = w;
  }
  return r;
}

}  // namespace aeroblocks::analysis
