// A one-line progress bar on stderr, drawn only on an interactive terminal.
#pragma once

#include <chrono>
#include <string>

namespace aeroblocks::cli {

class ProgressBar {
 public:
  explicit ProgressBar(std::string label);
  ~ProgressBar();
  // fraction in [0, 1]; detail is printed after the bar ("t = 3.2 / 10 s, x40 real time").
  void update(double fraction, const std::string& detail);
  void done();
  // Whether the bar is drawn (an interactive terminal, not CI).
  bool enabled() const { return enabled_; }
  // Prints a whole line above the bar (the bar is redrawn by the next update).
  void print_line(const std::string& line);

 private:
  std::string label_;
  bool enabled_;
  bool drawn_ = false;
};

// "t = 3.20 / 10 s  (12.3x real time)" for a simulation started at `started`.
std::string simulation_progress_text(double t, double stop, std::chrono::steady_clock::time_point started);

}  // namespace aeroblocks::cli
