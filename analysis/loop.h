// Loop analysis: a feedback loop broken at an output port, its loop transfer function, Bode
// and Nyquist data and its gain and phase margins, for continuous and sampled-data loops.
//
// Breaking: every link from BLOCK.PORT is re-driven by an injected source (the port's block
// still computes the port, which is measured); the diagram so opened is linearized
// (linearize.h) from the injection to the port, giving the return T. The loop transfer
// function is L = -T, the convention of negative feedback: the closed loop is stable when
// 1 + L has no zeros in the right half-plane (outside the unit circle), so a gain margin is
// -20 log10 |L| where arg L = -180 deg and a phase margin 180 deg + arg L where |L| = 1.
// Sampled-data loops (discrete blocks feeding the continuous part) are evaluated at
// z = exp(j w T) up to the Nyquist frequency pi / T; the injection is then held over each
// frame, exact when the broken port is a discrete signal (a hold's output, a controller's).
#pragma once

#include <complex>
#include <memory>
#include <string>
#include <vector>

#include "analysis/diagram_source.h"
#include "analysis/linearize.h"

namespace aeroblocks::analysis {

struct LoopOptions {
  std::string break_port;           // BLOCK.PORT, or BLOCK.PORT[i] for one element of a vector port (the others closed)
  std::vector<Override> overrides;  // --set
  LinearizeOptions linearize;       // operating point and discrete policy
  int points = 2000;                // frequency grid (log-spaced)
  double w_min = 0.0, w_max = 0.0;  // rad/s; 0: from the eigenvalues (and pi / T)
};

struct Margin {
  bool exists = false;
  double value = 0.0;      // dB (gain) or deg (phase)
  double frequency = 0.0;  // rad/s
};

struct LoopResult {
  std::string file, port;
  double sample_period = 0.0;
  std::vector<double> w;                  // rad/s
  std::vector<std::complex<double>> L;    // L(j w)
  Margin gain, phase;                     // the smallest in magnitude
  std::vector<Margin> gain_crossings, phase_crossings;  // every one found, increasing frequency
};

// The frequency grid of loop_margins: log-spaced; 0 bounds come from the eigenvalues (and pi / T).
struct LoopGrid {
  int points = 2000;
  double w_min = 0.0, w_max = 0.0;
  double relative_tolerance = 1e-15;  // of the crossover frequencies (bisection)
};

// L on the grid and the margins of a loop model (the return from the injection to the broken
// port, element `element`): what LoopAnalysis::run does after linearizing.
LoopResult loop_margins(const LinearModel& model, int element, const LoopGrid& grid);

// L(j w) of the loop model (the return's negative), continuous or sampled.
std::complex<double> loop_response(const LinearModel& model, int element, double w);

// The loop model with channels `others` closed (u_j = y_j for j in others: negative feedback
// as in the diagram) and only channel `keep` left broken: 1 input, 1 output.
LinearModel close_other_channels(const LinearModel& model, int keep);

class LoopAnalysis {
 public:
  LoopAnalysis(std::shared_ptr<const DiagramSource> source, LoopOptions options);
  // The loop at the fixed overrides plus `extra` (a sweep value).
  LoopResult run(const std::vector<Override>& extra = {}) const;
  // The linear model from the injection to the broken element, the port's other elements
  // closed (loop-at-a-time): one input, one output. InputError when the element is not in a
  // loop, unless require_loop is false (a design evaluates loops at zero gains too).
  LinearModel model(const std::vector<Override>& extra = {}, bool require_loop = true) const;
  int element() const { return 0; }  // of model()

 private:
  void check_port();  // the port exists and has the element; its width

  std::shared_ptr<const DiagramSource> source_;
  LoopOptions options_;
  std::string block_, port_;
  int element_ = 0, width_ = 1;
};

// Several channels broken at once (`aeroblocks loop --break A --break B ...`): each channel
// alone with the others closed (loop-at-a-time margins), and the multivariable loop with all
// of them broken, L(jw) = -T(jw) (m x m), through the singular values of the return
// difference I + L: sigma_min(I + L(jw)) >= s at every w guarantees stability under
// simultaneous independent gains in [1/(1+s), 1/(1-s)] or phases within +/- 2 asin(s/2) in
// every channel (the multivariable disk margin).
struct MultiLoopResult {
  std::string file;
  std::vector<std::string> channels;  // "pseudo.q[0]"
  std::vector<LoopResult> each;       // loop-at-a-time, per channel
  double sample_period = 0.0;
  std::vector<double> w, sigma_min, sigma_max;  // of I + L(jw)
  double smallest = 0.0, smallest_w = 0.0;      // min over w of sigma_min
  double guaranteed_gain_low_db() const;        // 20 log10(1/(1+s)) (negative)
  double guaranteed_gain_high_db() const;       // 20 log10(1/(1-s)), infinite for s >= 1
  double guaranteed_phase_deg() const;          // 2 asin(s/2)
};

class MultiLoopAnalysis {
 public:
  // options.break_port is ignored; `ports` (BLOCK.PORT or BLOCK.PORT[i]; a vector port
  // without [i] is every element) are the channels.
  MultiLoopAnalysis(std::shared_ptr<const DiagramSource> source, std::vector<std::string> ports, LoopOptions options);
  MultiLoopResult run(const std::vector<Override>& extra = {}) const;
  // The m x m model from the injections to the channels, other elements of broken ports closed.
  LinearModel model(const std::vector<Override>& extra = {}) const;
  const std::vector<std::string>& channels() const { return channels_; }

 private:
  struct Port {
    std::string block, port;
    int width = 1;
  };
  std::shared_ptr<const DiagramSource> source_;
  LoopOptions options_;
  std::vector<Port> ports_;                          // distinct ports broken
  std::vector<std::pair<int, int>> selected_;        // (port, element) per channel
  std::vector<std::string> channels_;
};

}  // namespace aeroblocks::analysis
