#include "runtime/core/sample_time.h"

#include <sstream>

namespace aeroblocks {

const char* to_string(SampleKind kind) {
  switch (kind) {
    case SampleKind::kContinuous: return "continuous";
    case SampleKind::kDiscrete: return "discrete";
    case SampleKind::kInherited: return "inherited";
    case SampleKind::kConstant: return "constant";
  }
  return "?";
}

std::string SampleTime::describe() const {
  if (kind != SampleKind::kDiscrete) return to_string(kind);
  std::ostringstream s;
  s.precision(12);
  s << "discrete, period " << period << " s";
  if (offset != 0.0) s << ", offset " << offset << " s";
  return s.str();
}

}  // namespace aeroblocks
