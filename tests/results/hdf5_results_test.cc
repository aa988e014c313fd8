// `aeroblocks run --out run.h5` against the same run written as CSV and .meta.json: the
// independent second writer. Every value must come back with every bit.
#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "results/hdf5_results.h"
#include "runtime/core/errors.h"
#include "tests/support/paths.h"
#include "tests/support/scratch.h"

namespace aeroblocks::results {
namespace {

namespace fs = std::filesystem;

int run_cli(const std::string& args, std::string* output) {
  FILE* p = popen((testing::aeroblocks_binary() + " " + args + " 2>&1").c_str(), "r");
  std::array<char, 4096> buf;
  std::size_t n;
  while ((n = fread(buf.data(), 1, buf.size(), p)) > 0) output->append(buf.data(), n);
  const int st = pclose(p);
  return WIFEXITED(st) ? WEXITSTATUS(st) : -1;
}

TEST(Hdf5Results, HoldTheCsvBitsTheUnitsAndTheMetadata) {
  const fs::path dir = testing::scratch_path("h5");
  const std::string diagram = testing::source_dir() + "/diagrams/bact_open_loop.json";
  std::string out;
  const std::string common = " --set V_factor=1.02 --stop 0.5 --no-plot";
  ASSERT_EQ(run_cli("run " + diagram + common + " --out " + (dir / "r.csv").string(), &out), 0) << out;
  ASSERT_EQ(run_cli("run " + diagram + common + " --out " + (dir / "r.h5").string(), &out), 0) << out;
  EXPECT_FALSE(fs::exists(dir / "r.meta.json.h5"));
  const auto csv = read_csv(dir / "r.csv");
  RunContext context;
  const auto h5 = read_hdf5(dir / "r.h5", &context);
  EXPECT_EQ(h5.columns, csv.columns);
  ASSERT_EQ(h5.rows(), csv.rows());
  EXPECT_GT(h5.rows(), 400u);
  EXPECT_EQ(h5.data, csv.data);  // the CSV's shortest round-trip text reads back exactly

  std::ifstream meta_in(dir / "r.meta.json");
  const auto meta = nlohmann::json::parse(meta_in);
  EXPECT_EQ(context.program, meta["program"].get<std::string>());
  EXPECT_EQ(context.diagram, diagram);
  EXPECT_EQ(context.diagram_hash, meta["diagram_fnv1a64"].get<std::string>());
  EXPECT_EQ(context.overrides, (std::vector<std::string>{"V_factor=1.02", meta["overrides"][1].get<std::string>()}));
  EXPECT_EQ(h5.stats.method, meta["solver"].get<std::string>());
  EXPECT_TRUE(h5.ok);
  ASSERT_EQ(h5.units.size(), meta["columns"].size());
  for (std::size_t c = 0; c < h5.units.size(); ++c) {
    const auto& unit = meta["columns"][c]["unit"];
    EXPECT_EQ(h5.units[c], unit.is_null() ? "" : unit.get<std::string>()) << h5.columns[c];
  }
  EXPECT_EQ(h5.units[h5.columns.size() > 2 ? 2 : 0], "rad");  // theta
}

TEST(Hdf5Results, AFileThatIsNotHdf5IsAnInputErrorNamingIt) {
  const fs::path p = testing::scratch_path("not.h5");
  std::ofstream(p) << "t,y\n0,1\n";
  try {
    read_hdf5(p);
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("not.h5"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("not an HDF5 file"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace aeroblocks::results
