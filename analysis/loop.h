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
  std::string break_port;           // BLOCK.PORT, or BLOCK.PORT[i] for one element of a vector port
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

class LoopAnalysis {
 public:
  LoopAnalysis(std::shared_ptr<const DiagramSource> source, LoopOptions options);
  // The loop at the fixed overrides plus `extra` (a sweep value).
  LoopResult run(const std::vector<Override>& extra = {}) const;
  // The linear model from the injection to the broken port. InputError when the port is not
  // in a loop, unless require_loop is false (a design evaluates loops at zero gains too).
  LinearModel model(const std::vector<Override>& extra = {}, bool require_loop = true) const;
  int element() const { return element_; }

 private:
  void check_port();  // the port exists and has the element; its width

  std::shared_ptr<const DiagramSource> source_;
  LoopOptions options_;
  std::string block_, port_;
  int element_ = 0, width_ = 1;
};

}  // namespace aeroblocks::analysis
