// Ticks, tick labels and the palette: shared by the library and the Qt rendering module
// (plot/qt/), so this file depends on nothing but the standard library.
#include <algorithm>
#include <cmath>
#include <cstdio>

#include "plot/plot.h"

namespace aeroblocks::plot {

Ticks nice_ticks(double lo, double hi, int target) {
  Ticks ticks;
  if (!(hi > lo) || !std::isfinite(lo) || !std::isfinite(hi)) {
    ticks.step = 1.0;
    if (std::isfinite(lo)) ticks.values.push_back(lo);
    return ticks;
  }
  target = std::max(target, 2);
  const double raw = (hi - lo) / target;
  const double magnitude = std::pow(10.0, std::floor(std::log10(raw)));
  const double fraction = raw / magnitude;
  // The smallest of 1, 2, 5, 10 (times the magnitude) not much below the raw step.
  double nice = 10.0;
  if (fraction <= 1.5) nice = 1.0;
  else if (fraction <= 3.0) nice = 2.0;
  else if (fraction <= 7.0) nice = 5.0;
  return ticks_at(lo, hi, nice * magnitude);
}

Ticks ticks_at(double lo, double hi, double step) {
  Ticks ticks;
  ticks.step = step;
  if (!(step > 0) || !std::isfinite(lo) || !std::isfinite(hi)) return ticks;
  // Integer multiples, so 0.30000000000000004 never appears: k * step with k an integer.
  const double first = std::ceil(lo / step - 1e-9);
  const double last = std::floor(hi / step + 1e-9);
  for (double k = first; k <= last; k += 1.0) {
    const double v = k * step;
    ticks.values.push_back(std::abs(v) < step * 1e-9 ? 0.0 : v);
  }
  return ticks;
}

std::pair<double, double> nice_limits(double lo, double hi, int target) {
  if (!std::isfinite(lo) || !std::isfinite(hi)) return {0.0, 1.0};
  if (hi < lo) std::swap(lo, hi);
  if (hi - lo <= 1e-12 * std::max(1.0, std::abs(hi))) {
    // Constant data: centre it in an interval of a sensible size.
    const double half = lo == 0.0 ? 1.0 : 0.1 * std::abs(lo);
    lo -= half;
    hi += half;
  }
  const double step = nice_ticks(lo, hi, target).step;
  return {std::floor(lo / step + 1e-9) * step, std::ceil(hi / step - 1e-9) * step};
}

std::string format_tick(double value, double step) {
  if (std::abs(value) < std::abs(step) * 1e-9) value = 0.0;
  const double magnitude = std::max(std::abs(value), std::abs(step));
  char buffer[64];
  if (magnitude >= 1e6 || (magnitude > 0 && magnitude < 1e-4)) {
    // Exponent form with enough mantissa digits to tell neighbouring ticks apart.
    const auto exponent_of = [](double v) { return static_cast<int>(std::floor(std::log10(std::abs(v)))); };
    const int digits = std::clamp(exponent_of(value != 0.0 ? value : step) - exponent_of(step), 0, 6);
    std::snprintf(buffer, sizeof buffer, "%.*e", digits, value);
    // 1.0e+06 -> 1.0e6: shorter and still unambiguous.
    std::string s = buffer;
    const auto e = s.find('e');
    if (e != std::string::npos) {
      std::string mantissa = s.substr(0, e);
      std::string exponent = s.substr(e + 1);
      const bool negative = exponent[0] == '-';
      exponent.erase(0, 1);
      exponent.erase(0, std::min(exponent.find_first_not_of('0'), exponent.size() - 1));
      s = mantissa + "e" + (negative ? "-" : "") + exponent;
    }
    return s;
  }
  const int decimals = std::clamp(-static_cast<int>(std::floor(std::log10(std::abs(step)) + 1e-9)), 0, 10);
  std::snprintf(buffer, sizeof buffer, "%.*f", decimals, value);
  std::string s = buffer;
  if (s.find_first_not_of("-0.") == std::string::npos && s[0] == '-') s.erase(0, 1);  // "-0.0"
  return s;
}

const std::vector<std::string>& palette() {
  // Okabe & Ito (2008), ordered so that the first colours differ most in print and for
  // colour-blind readers; yellow is left out (too pale on white).
  static const std::vector<std::string> colors = {"#0072B2", "#D55E00", "#009E73", "#CC79A7",
                                                  "#E69F00", "#56B4E9", "#000000"};
  return colors;
}

}  // namespace aeroblocks::plot
