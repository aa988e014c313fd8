// The whole BACT design through the command line (population 64 x 100 generations, seed 1):
// the closed-loop flutter speed against the paper's requirement (126.37 m/s there, at least
// 125 m/s here), the pitch mode stabilised below it, the plunge damping near its open-loop
// value, the gains written into a copy of the diagram, and that copy re-analysed by the
// flutter command giving the same closed-loop flutter speed.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <sys/wait.h>
#include <unistd.h>
#include "tests/support/paths.h"

namespace {

namespace fs = std::filesystem;

std::string slurp(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

int run(const std::string& arguments, const fs::path& log) {
  const std::string command = std::string("CI=1 ") + ::aeroblocks::testing::aeroblocks_binary() + " " + arguments + " >" + log.string() + " 2>&1";
  const int status = std::system(command.c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

TEST(DesignBact, ClosedLoopFlutterSpeedReachesThePapersGain) {
  const std::string dir = std::string(::aeroblocks::testing::source_dir()) + "/diagrams/";
  const fs::path work = fs::temp_directory_path() / ("aeroblocks_design_" + std::to_string(::getpid()));
  fs::remove_all(work);
  fs::create_directories(work);
  const fs::path copy = work / "bact_analog_pi.json";
  fs::copy_file(dir + "bact_analog_pi.json", copy);
  ASSERT_EQ(run("design " + dir + "bact_analog_pi.json --target " + dir + "targets/bact_target.json --seed 1 --generations 100 "
                "--population 64 --write-gains " + copy.string() + " --out " + (work / "out").string(),
                work / "design.log"),
            0)
      << slurp(work / "design.log");
  const auto j = nlohmann::json::parse(slurp(work / "out" / "design.json"));
  ASSERT_TRUE(j["closed_loop"]["flutter_value"].is_number()) << j.dump(2);
  const double vf_open = j["open_loop"]["flutter_value"].get<double>();
  const double vf_closed = j["closed_loop"]["flutter_value"].get<double>();
  EXPECT_NEAR(vf_open, 108.66, 0.05);
  EXPECT_GE(vf_closed, 125.0);
  EXPECT_GE(vf_closed / vf_open - 1.0, 0.15);  // the paper: +15%
  EXPECT_EQ(j["ga"]["evaluations"].get<long>(), 64 + 100 * 64);

  // The V-g table: pitch stable below the closed-loop flutter speed, plunge damping within
  // 30% of its open-loop value up to there.
  std::ifstream csv(work / "out" / "design_vg.csv");
  std::string line;
  std::getline(csv, line);
  ASSERT_EQ(line.rfind("V,plunge_g_target,plunge_g_open,plunge_g_closed", 0), 0u) << line;
  int rows = 0;
  while (std::getline(csv, line)) {
    std::vector<double> v;
    std::stringstream s(line);
    for (std::string cell; std::getline(s, cell, ',');) v.push_back(std::stod(cell));
    ASSERT_EQ(v.size(), 11u);
    const double V = v[0], plunge_open = v[2], plunge_closed = v[3], pitch_open = v[7], pitch_closed = v[8];
    if (V < vf_closed) {
      EXPECT_LT(pitch_closed, 0.0) << "V = " << V;
    }
    if (V > vf_open + 1 && V < vf_closed) {
      EXPECT_GT(pitch_open, 0.0);
    }
    if (V < vf_closed) {
      EXPECT_LT(std::abs(plunge_closed - plunge_open), 0.3 * std::abs(plunge_open)) << "V = " << V;
    }
    ++rows;
  }
  EXPECT_EQ(rows, 141);

  // The gains went into the copy; the flutter command finds the same closed-loop speed there.
  const auto written = nlohmann::json::parse(slurp(copy));
  for (const auto& b : written["blocks"])
    if (b["id"] == "pi") {
      EXPECT_EQ(b["params"]["kp"], j["kp"]);
      EXPECT_EQ(b["params"]["ki"], j["ki"]);
    }
  ASSERT_EQ(run("flutter " + copy.string() + " --sweep V=20:160:0.25 --out " + (work / "check").string(), work / "flutter.log"), 0)
      << slurp(work / "flutter.log");
  const auto f = nlohmann::json::parse(slurp(work / "check" / "flutter.json"));
  EXPECT_NEAR(f["flutter_value"].get<double>(), vf_closed, 1e-3);
  fs::remove_all(work);
}

}  // namespace
