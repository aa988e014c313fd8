// A scratch directory of this test process. ctest runs every test case as its own process,
// several at once, so files in the shared temp directory must not have fixed names: two cases
// writing "/tmp/x.txt" at the same time read each other's output.
#pragma once

#include <unistd.h>

#include <filesystem>
#include <string>

namespace aeroblocks::testing {

// <temp>/aeroblocks_test_<pid>/<name>; the directory is created on first use.
inline std::filesystem::path scratch_path(const std::string& name) {
  const auto dir = std::filesystem::temp_directory_path() / ("aeroblocks_test_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  return dir / name;
}

}  // namespace aeroblocks::testing
