#include "editor-cli/progress.h"

#include <unistd.h>

#include <cstdio>
#include <cstdlib>

#include "editor-cli/commands.h"

namespace aeroblocks::cli {

bool interactive_terminal() {
  const char* ci = std::getenv("CI");
  return isatty(STDOUT_FILENO) && isatty(STDERR_FILENO) && (ci == nullptr || *ci == '\0');
}

ProgressBar::ProgressBar(std::string label) : label_(std::move(label)), enabled_(interactive_terminal()) {}

ProgressBar::~ProgressBar() { done(); }

void ProgressBar::update(double fraction, const std::string& detail) {
  if (!enabled_) return;
  constexpr int kWidth = 30;
  fraction = fraction < 0 ? 0 : fraction > 1 ? 1 : fraction;
  const int filled = static_cast<int>(fraction * kWidth + 0.5);
  std::string bar(filled, '=');
  bar += std::string(kWidth - filled, ' ');
  std::fprintf(stderr, "\r%s [%s] %3d%%  %s\033[K", label_.c_str(), bar.c_str(), static_cast<int>(fraction * 100), detail.c_str());
  std::fflush(stderr);
  drawn_ = true;
}

void ProgressBar::done() {
  if (drawn_) {
    std::fprintf(stderr, "\r\033[K");
    std::fflush(stderr);
    drawn_ = false;
  }
}

void ProgressBar::print_line(const std::string& line) {
  done();
  std::fprintf(stderr, "%s\n", line.c_str());
  std::fflush(stderr);
}

std::string simulation_progress_text(double t, double stop, std::chrono::steady_clock::time_point started) {
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  char text[128];
  std::snprintf(text, sizeof text, "t = %.3g / %.3g s  (%.3gx real time)", t, stop, wall > 0 ? t / wall : 0.0);
  return text;
}

}  // namespace aeroblocks::cli
