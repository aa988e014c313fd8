// Sample times as blocks declare them (seconds) and as the compiler resolves them (ticks).
#pragma once

#include <cstdint>
#include <string>

namespace aeroblocks {

// Simulation time is counted in integer ticks of a resolution fixed per diagram (default 1 ns),
// so that sample hits offset + k * period are exact integers and coincident rates coincide.
using Tick = std::int64_t;

enum class SampleKind {
  kContinuous,  // evaluated at every solver evaluation; may own continuous states
  kDiscrete,    // evaluated only at its own hits offset + k * period; holds outputs between
  kInherited,   // takes the rate of its drivers (continuous if any driver is)
  kConstant,    // evaluated once at initialization
};

struct SampleTime {
  SampleKind kind = SampleKind::kInherited;
  double period = 0.0;  // seconds, kDiscrete only
  double offset = 0.0;  // seconds, kDiscrete only, 0 <= offset < period

  static SampleTime continuous() { return {SampleKind::kContinuous, 0.0, 0.0}; }
  static SampleTime discrete(double period, double offset = 0.0) {
    return {SampleKind::kDiscrete, period, offset};
  }
  static SampleTime inherited() { return {SampleKind::kInherited, 0.0, 0.0}; }
  static SampleTime constant() { return {SampleKind::kConstant, 0.0, 0.0}; }

  std::string describe() const;
};

const char* to_string(SampleKind kind);

}  // namespace aeroblocks
