// map_points (analysis/point_map.h): results in index order and identical for any number of
// threads, failures kept per point, progress counted to the end.
#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <stdexcept>
#include <thread>

#include "analysis/point_map.h"
#include "runtime/core/errors.h"

namespace aeroblocks::analysis {
namespace {

// A point whose result depends on its index alone, with work that varies so that threads
// finish out of order: the partial sums of the Leibniz series, whose limit is pi / 4.
PointResult leibniz(std::size_t i) {
  const std::size_t terms = 1000 + 37 * ((i * 7919) % 101);
  double sum = 0.0;
  for (std::size_t k = 0; k < terms; ++k) sum += (k % 2 ? -1.0 : 1.0) / static_cast<double>(2 * k + 1);
  return {{static_cast<double>(i), sum, static_cast<double>(terms)}, true, ""};
}

TEST(PointMap, ResultsAreInIndexOrderAndIdenticalForAnyThreadCount) {
  const std::size_t n = 97;
  const auto one = map_points(n, leibniz, {.threads = 1, .progress = {}});
  ASSERT_EQ(one.size(), n);
  for (std::size_t i = 0; i < n; ++i) {
    EXPECT_EQ(one[i].values[0], static_cast<double>(i));
    // The alternating series' error is below its first omitted term (an independent bound).
    EXPECT_LT(std::abs(one[i].values[1] - M_PI / 4), 1.0 / (2 * one[i].values[2] + 1));
  }
  for (int threads : {2, 3, 8}) {
    const auto many = map_points(n, leibniz, {.threads = threads, .progress = {}});
    for (std::size_t i = 0; i < n; ++i) EXPECT_EQ(many[i].values, one[i].values) << threads << " threads, point " << i;
  }
}

TEST(PointMap, AFailingPointKeepsItsErrorAndTheOthersTheirResults) {
  const auto results = map_points(6, [](std::size_t i) -> PointResult {
    if (i == 2) throw InputError(ErrorLocation{"d.json", "aero", "V"}, "expected a positive speed");
    if (i == 4) throw std::runtime_error("diverged");
    return {{static_cast<double>(i)}, true, ""};
  }, {.threads = 3, .progress = {}});
  EXPECT_FALSE(results[2].ok);
  EXPECT_TRUE(results[2].input_error);
  EXPECT_NE(results[2].error.find("block 'aero'"), std::string::npos) << results[2].error;
  EXPECT_FALSE(results[4].ok);
  EXPECT_FALSE(results[4].input_error);
  EXPECT_EQ(results[4].error, "diverged");
  for (std::size_t i : {0u, 1u, 3u, 5u}) EXPECT_EQ(results[i].values, std::vector<double>{static_cast<double>(i)});
}

TEST(PointMap, ProgressIsReportedFromTheCallingThreadUpToTheTotal) {
  const auto caller = std::this_thread::get_id();
  std::size_t last = 0;
  bool same_thread = true;
  map_points(20, leibniz, {.threads = 4, .progress = [&](std::size_t done, std::size_t total) {
                             same_thread &= std::this_thread::get_id() == caller;
                             EXPECT_EQ(total, 20u);
                             EXPECT_GE(done, last);
                             last = done;
                           }});
  EXPECT_EQ(last, 20u);
  EXPECT_TRUE(same_thread);
}

TEST(PointMap, ThreadsAreTheRequestOrTheCoresNeverMoreThanThePoints) {
  const int cores = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  EXPECT_EQ(point_threads(3, 10), 3);
  EXPECT_EQ(point_threads(8, 2), 2);  // one per point at the most
  EXPECT_EQ(point_threads(0, 1000), std::min(cores, 1000));
  EXPECT_EQ(point_threads(-1, 1000), std::min(cores, 1000));
  EXPECT_EQ(point_threads(4, 0), 1);  // at least one, even for an empty study
}

}  // namespace
}  // namespace aeroblocks::analysis
