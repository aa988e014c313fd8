// The linearize and flutter commands end to end: files written, numbers in them, exit codes
// and messages for bad input.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <sys/wait.h>
#include "tests/support/paths.h"

namespace {

namespace fs = std::filesystem;

struct Outcome {
  int code = -1;
  std::string out, err;
};

std::string slurp(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

Outcome run_with_environment(const std::string& environment, const std::string& arguments) {
  static int counter = 0;
  const fs::path dir = fs::temp_directory_path() / ("aeroblocks_analysis_cli_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const fs::path out = dir / ("out" + std::to_string(counter) + ".txt"), err = dir / ("err" + std::to_string(counter++) + ".txt");
  const std::string command = environment + "CI=1 " + ::aeroblocks::testing::aeroblocks_binary() + " " + arguments + " >" + out.string() + " 2>" + err.string();
  const int status = std::system(command.c_str());
  Outcome o;
  o.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  o.out = slurp(out);
  o.err = slurp(err);
  return o;
}

Outcome run(const std::string& arguments) { return run_with_environment("", arguments); }

const std::string kDiagrams = std::string(::aeroblocks::testing::source_dir()) + "/diagrams/";

TEST(AnalysisCli, FlutterWritesTablesPlotsAndTheFlutterSpeed) {
  const fs::path dir = fs::temp_directory_path() / ("aeroblocks_flutter_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  const auto o = run("flutter " + kDiagrams + "bact_open_loop.json --sweep V=20:160:0.25 --out " + dir.string());
  ASSERT_EQ(o.code, 0) << o.err;
  EXPECT_NE(o.out.find("flutter at V = 108.6"), std::string::npos) << o.out;
  EXPECT_NE(o.out.find("theta mode ("), std::string::npos) << o.out;
  const auto j = nlohmann::json::parse(slurp(dir / "flutter.json"));
  EXPECT_NEAR(j["flutter_value"].get<double>(), 108.66, 0.05);
  EXPECT_EQ(j["parameter_key"], "aero.V");
  // 561 rows plus the header in each table.
  for (const char* name : {"v_g.csv", "v_omega.csv", "eigenvalues.csv"}) {
    const std::string text = slurp(dir / name);
    EXPECT_EQ(std::count(text.begin(), text.end(), '\n'), 562) << name;
    EXPECT_EQ(text.rfind("V,", 0), 0u) << name;
  }
  EXPECT_TRUE(fs::exists(dir / "flutter.png"));
  EXPECT_TRUE(fs::exists(dir / "flutter.svg"));
  EXPECT_GT(fs::file_size(dir / "flutter.png"), 1000u);
}

TEST(AnalysisCli, LinearizeWritesTheModel) {
  const fs::path file = fs::temp_directory_path() / ("aeroblocks_lin_" + std::to_string(::getpid()) + ".json");
  const auto o = run("linearize " + kDiagrams + "bact_open_loop.json --set V=100 --input flap.y --output wing.q --out " + file.string());
  ASSERT_EQ(o.code, 0) << o.err;
  const auto j = nlohmann::json::parse(slurp(file));
  ASSERT_EQ(j["A"].size(), 4u);
  ASSERT_EQ(j["B"][0].size(), 3u);
  ASSERT_EQ(j["C"].size(), 2u);
  EXPECT_EQ(j["states"][1]["name"], "wing.x[1]");
  EXPECT_EQ(j["states"][1]["label"], "theta");
  EXPECT_EQ(j["about"], "initial state");
  // theta' row: dtheta/dt = theta' exactly.
  EXPECT_NEAR(j["A"][1][3].get<double>(), 1.0, 1e-9);
}

// Issue 12's reproducer from the command line: flutter and divergence from V = 5.
TEST(AnalysisCli, TypicalSectionPrintsFlutterAndDivergenceWithTheirSummaries) {
  const fs::path dir = fs::temp_directory_path() / ("aeroblocks_typical_" + std::to_string(::getpid()));
  const auto o = run("flutter " + std::string(::aeroblocks::testing::source_dir()) +
                     "/tests/analysis/typical_section.json --sweep V=5:150:0.5 --out " + dir.string());
  ASSERT_EQ(o.code, 0) << o.err;
  EXPECT_NE(o.out.find("flutter at V = 24.21"), std::string::npos) << o.out;
  EXPECT_NE(o.out.find("static divergence at V = 70.71"), std::string::npos) << o.out;
  EXPECT_NE(o.out.find("Mach = "), std::string::npos) << o.out;
  const std::string summary = slurp(dir / "summary.csv");
  EXPECT_EQ(summary.rfind("mode,V,V,k,g,f_hz,rho,mach,q,eas\n", 0), 0u) << summary.substr(0, 80);
  EXPECT_EQ(std::count(summary.begin(), summary.end(), '\n'), 1 + 2 * 291);
}

// The digital loop linearizes to its sampled-data model and its flutter is found.
TEST(AnalysisCli, DigitalLoopLinearizesInDiscreteTimeAndHasAFlutterSpeed) {
  auto o = run("linearize " + kDiagrams + "bact_digital_pi.json");
  ASSERT_EQ(o.code, 0) << o.err;
  const auto j = nlohmann::json::parse(o.out);
  EXPECT_DOUBLE_EQ(j["sample_period"].get<double>(), 0.005);
  EXPECT_EQ(j["A"].size(), j["states"].size());
  o = run("flutter " + kDiagrams + "bact_digital_pi.json --sweep V=100:160:1 --out " +
          (fs::temp_directory_path() / ("aeroblocks_digital_" + std::to_string(::getpid()))).string());
  ASSERT_EQ(o.code, 0) << o.err;
  EXPECT_NE(o.out.find("sampled-data model over 0.005 s"), std::string::npos) << o.out;
  EXPECT_NE(o.out.find("flutter at V = 125."), std::string::npos) << o.out;
}

// Flutter by simulation through the command line: the linear method's files and line format,
// a Mach sweep's boundary, and its bad input (exit 2, the option named, points.csv kept).
TEST(AnalysisCli, SimulatedFlutterWritesTheLinearMethodsFilesAndLine) {
  const fs::path dir = fs::temp_directory_path() / ("aeroblocks_simulate_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  auto o = run("flutter " + kDiagrams + "bact_open_loop.json --method simulate --sweep V=100:116:4 --record 3 --out " +
               dir.string());
  ASSERT_EQ(o.code, 0) << o.err;
  EXPECT_NE(o.out.find("flutter at V = 108."), std::string::npos) << o.out;
  EXPECT_NE(o.out.find("  V = 108."), std::string::npos) << o.out;  // the flight summary line
  for (const char* f : {"v_g.csv", "v_omega.csv", "summary.csv", "flutter.json", "points.csv"})
    EXPECT_TRUE(fs::exists(dir / f)) << f;
  const auto j = nlohmann::json::parse(slurp(dir / "flutter.json"));
  EXPECT_NEAR(j["flutter_value"].get<double>(), 108.66, 0.005 * 108.66);
  const std::string vg = slurp(dir / "v_g.csv");
  EXPECT_EQ(std::count(vg.begin(), vg.end(), '\n'), 6);  // header + 5 points

  // Bad input: an unknown method, nothing to identify, a second sweep for the linear method.
  o = run("flutter " + kDiagrams + "bact_open_loop.json --method simulated --sweep V=100:116:4");
  EXPECT_EQ(o.code, 2);
  EXPECT_NE(o.err.find("--method"), std::string::npos) << o.err;
  fs::remove_all(dir);
  o = run("flutter " + kDiagrams + "bact_open_loop.json --method simulate --sweep V=100:116:4 --record 3 --disturbance theta0=0 --out " +
          dir.string());
  EXPECT_EQ(o.code, 2);
  EXPECT_NE(o.err.find("--disturbance"), std::string::npos) << o.err;
  EXPECT_NE(o.err.find("5 of 5 points failed"), std::string::npos) << o.err;
  EXPECT_NE(slurp(dir / "points.csv").find("failed"), std::string::npos);  // what was computed is kept
  o = run("flutter " + kDiagrams + "bact_open_loop.json --sweep V=100:116:4 --sweep Mach=0.5,0.6");
  EXPECT_EQ(o.code, 2);
  EXPECT_NE(o.err.find("--method simulate"), std::string::npos) << o.err;
  o = run("flutter " + kDiagrams + "bact_open_loop.json --sweep V=100:116:4 --record 3");
  EXPECT_EQ(o.code, 2);
  EXPECT_NE(o.err.find("--record applies to --method simulate"), std::string::npos) << o.err;
}

TEST(AnalysisCli, BadInputExitsWithCodeTwoAndNamesTheProblem) {
  auto o = run("linearize " + kDiagrams + "bact_digital_pi.json --discrete refuse");
  EXPECT_EQ(o.code, 2);
  EXPECT_NE(o.err.find("'hold'"), std::string::npos) << o.err;
  // Rates without a common base period: the hold at 5.00001 ms beside the 5 ms loop.
  auto doc = nlohmann::json::parse(slurp(kDiagrams + "bact_digital_pi.json"));
  for (auto& b : doc["blocks"])
    if (b["id"] == "hold") b["sample_time"]["period"] = 0.00500001;
  const fs::path odd = fs::temp_directory_path() / ("aeroblocks_odd_rates_" + std::to_string(::getpid()) + ".json");
  std::ofstream(odd) << doc.dump();
  o = run("linearize " + odd.string());
  EXPECT_EQ(o.code, 2) << o.out;
  EXPECT_NE(o.err.find("no common base period"), std::string::npos) << o.err;
  o = run("flutter " + kDiagrams + "bact_open_loop.json --sweep W=1:2:0.1");
  EXPECT_EQ(o.code, 2);
  EXPECT_NE(o.err.find("'W'"), std::string::npos) << o.err;
  o = run("flutter " + kDiagrams + "bact_open_loop.json --sweep V=20:10:1");
  EXPECT_EQ(o.code, 2);
  o = run("linearize " + kDiagrams + "bact_open_loop.json --input wing.q");
  EXPECT_EQ(o.code, 2);
  EXPECT_NE(o.err.find("source block"), std::string::npos) << o.err;
}

// The genetic algorithm is an optional module (analysis/genetic_algorithm.h): without it the
// design refuses with what to install, and the rest of the commands never needed it.
TEST(AnalysisCli, DesignWithoutTheGeneticAlgorithmModuleSaysWhatToInstall) {
  const std::string no_modules = "AEROBLOCKS_MODULE_DIR=" + (fs::temp_directory_path() / "aeroblocks_no_modules").string() + " ";
  const std::string command = "design " + kDiagrams + "bact_analog_pi.json --target " + kDiagrams +
                              "targets/bact_target.json --generations 2 --population 8 --out " +
                              (fs::temp_directory_path() / ("aeroblocks_no_ga_" + std::to_string(::getpid()))).string();
  auto o = run_with_environment(no_modules, command);
  EXPECT_EQ(o.code, 2) << o.err;
  EXPECT_NE(o.err.find("pagmo2 (Debian libpagmo-dev"), std::string::npos) << o.err;
  EXPECT_NE(o.err.find("libaeroblocks_pagmo_ga.so is not in"), std::string::npos) << o.err;
  o = run_with_environment(no_modules, "flutter " + kDiagrams + "bact_open_loop.json --sweep V=100:110:5 --out " +
                                           (fs::temp_directory_path() / ("aeroblocks_no_ga_f_" + std::to_string(::getpid()))).string());
  EXPECT_EQ(o.code, 0) << o.err;  // the tables are written; the plots are skipped with a note
  EXPECT_NE(o.err.find("Qt"), std::string::npos) << o.err;
}

}  // namespace
