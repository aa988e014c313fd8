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

}  // namespace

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
  LinearModel m = linearize(std::move(spec), lin);
  if (!require_loop) return m;
  // Not in a loop: the port does not depend on the injection at any frequency.
  bool depends = m.D.cwiseAbs().maxCoeff() > 0.0;
  if (!depends && m.A.rows() > 0) {
    Eigen::MatrixXd power = m.B.col(element_);
    for (Eigen::Index k = 0; k < m.A.rows() && !depends; ++k) {
      depends = std::abs((m.C.row(element_) * power)(0)) > 1e-12 * std::max(1.0, m.C.cwiseAbs().maxCoeff() * power.cwiseAbs().maxCoeff());
      power = m.A * power;
    }
  }
  if (!depends)
    throw InputError(ErrorLocation{file, block_, "--break"},
                     block_ + "." + port_ + " is not in a loop: with the link opened, nothing that reaches it depends on it");
  return m;
}

LoopResult LoopAnalysis::run(const std::vector<Override>& extra) const {
  LoopGrid grid;
  grid.points = options_.points;
  grid.w_min = options_.w_min;
  grid.w_max = options_.w_max;
  LoopResult r = loop_margins(model(extra), element_, grid);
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
    if ((magnitude_minus_one(La) < 0) != (magnitude_minus_one(Lb) < 0)) {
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

}  // namespace aeroblocks::analysis
