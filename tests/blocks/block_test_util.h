// Helpers shared by the block unit tests.
#pragma once

#include <gtest/gtest.h>

#include <functional>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>

#include "runtime/core/errors.h"
#include "tests/support/block_harness.h"

namespace aeroblocks::testing {

// `make` must throw an InputError that names the block under test, `field`, and contains
// `text` in its message.
inline void expect_input_error(const std::function<void()>& make, const std::string& field,
                               const std::string& text) {
  try {
    make();
    ADD_FAILURE() << "accepted; expected an InputError on field '" << field << "'";
  } catch (const InputError& e) {
    EXPECT_EQ(e.where().block, "under_test") << e.what();
    EXPECT_EQ(e.where().field, field) << e.what();
    EXPECT_NE(std::string(e.what()).find(text), std::string::npos)
        << "message '" << e.what() << "' lacks '" << text << "'";
  }
}

// The same for a harness built from (type, params, widths, sample_time).
inline void expect_bad_params(const std::string& type, const nlohmann::json& params,
                              const std::string& field, const std::string& text,
                              std::vector<int> widths = {},
                              std::optional<SampleTime> sample_time = std::nullopt) {
  expect_input_error([&] { BlockHarness h(type, params, widths, sample_time); }, field, text);
}

// A harness for `type` built from its schema's example_params. Inherited inputs get width 1
// (or the first of 2..4 that the block accepts); a block that asks for a sample_time gets a
// discrete one of period 0.1 s. Throws the last InputError if nothing works.
inline std::unique_ptr<BlockHarness> example_harness(const std::string& type,
                                                     std::optional<SampleTime>* used_sample_time = nullptr) {
  const auto* entry = BlockRegistry::global().find(type);
  if (!entry) throw std::invalid_argument("no block type " + type);
  std::optional<SampleTime> st;
  for (int attempt = 0;; ++attempt) {
    try {
      std::unique_ptr<BlockHarness> h;
      for (int width = 1; width <= 4; ++width) {
        try {
          const std::vector<int> widths(16, width);
          h = std::make_unique<BlockHarness>(type, entry->schema.example_params, widths, st);
          break;
        } catch (const InputError& e) {
          if (e.where().field == "sample_time" || width == 4) throw;
        }
      }
      if (used_sample_time) *used_sample_time = st;
      return h;
    } catch (const InputError& e) {
      if (e.where().field != "sample_time" || attempt > 0) throw;
      st = SampleTime::discrete(0.1);
    }
  }
}

}  // namespace aeroblocks::testing
