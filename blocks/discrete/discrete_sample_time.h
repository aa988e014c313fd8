// The sample time of a discrete block: the diagram must give one.
#pragma once

#include "runtime/core/registry.h"

namespace aeroblocks::blocks {

// config.sample_time if it is discrete; otherwise an InputError on field "sample_time"
// ("discrete.zoh needs a sample_time {period, offset}").
inline SampleTime require_discrete_sample_time(const BlockConfig& config, const std::string& type) {
  if (!config.sample_time || config.sample_time->kind != SampleKind::kDiscrete ||
      !(config.sample_time->period > 0.0)) {
    config.params.fail("sample_time", type + " needs a sample_time {period, offset} with period > 0");
  }
  return *config.sample_time;
}

}  // namespace aeroblocks::blocks
