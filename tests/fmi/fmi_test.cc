// FMI 2.0 export and import (docs/fmi.md). The independent check is the diagram itself: the
// plant exported as an FMU and stepped by fmi.cosim must give the bits of the same plant run in
// process behind the same 200 Hz sampling (diagrams/fmi/reference.json).
#include <dlfcn.h>
#include <sys/wait.h>

#include <array>
#include <cmath>
#include <cstdarg>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>

#include <gtest/gtest.h>
#include <zip.h>

#include "fmi/fmu_export.h"
#include "fmi/fmu_import.h"
#include "runtime/core/errors.h"
#include "runtime/sim/simulator.h"
#include "tests/support/allocation_counter.h"
#include "tests/support/paths.h"
#include "tests/support/scratch.h"

namespace aeroblocks::fmi {
namespace {

namespace fs = std::filesystem;
using testing::scratch_path;

const fs::path kData = FMI_TEST_DATA;

std::string read_text(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

// A folder holding the test diagrams and plant.fmu, exported from plant.json.
fs::path prepared_folder(const std::string& name) {
  const fs::path dir = scratch_path(name);
  fs::create_directories(dir);
  for (const char* f : {"plant.json", "reference.json", "import.json"})
    fs::copy_file(kData / f, dir / f, fs::copy_options::overwrite_existing);
  ExportOptions o;
  o.diagram = dir / "plant.json";
  o.output = dir / "plant.fmu";
  o.parameters = {"gain"};
  export_fmu(o);
  return dir;
}

// An archive from (name, bytes) entries, for hand-made FMUs.
void write_zip(const fs::path& path, const std::map<std::string, std::string>& entries) {
  int err = 0;
  zip_t* za = zip_open(path.c_str(), ZIP_CREATE | ZIP_TRUNCATE, &err);
  ASSERT_NE(za, nullptr);
  for (const auto& [name, bytes] : entries) {
    zip_source_t* src = zip_source_buffer(za, bytes.data(), bytes.size(), 0);
    ASSERT_GE(zip_file_add(za, name.c_str(), src, ZIP_FL_OVERWRITE), 0);
  }
  ASSERT_EQ(zip_close(za), 0);
}

std::string read_entry(const fs::path& archive, const std::string& name) {
  int err = 0;
  zip_t* za = zip_open(archive.c_str(), ZIP_RDONLY, &err);
  zip_stat_t st;
  zip_stat(za, name.c_str(), 0, &st);
  std::string bytes(st.size, '\0');
  zip_file_t* f = zip_fopen(za, name.c_str(), 0);
  zip_fread(f, bytes.data(), st.size);
  zip_fclose(f);
  zip_discard(za);
  return bytes;
}

// Every entry of `archive` with `replaced` ones swapped in (or dropped when empty).
std::map<std::string, std::string> entries_of(const fs::path& archive) {
  int err = 0;
  zip_t* za = zip_open(archive.c_str(), ZIP_RDONLY, &err);
  std::vector<std::string> names;
  for (zip_int64_t i = 0; i < zip_get_num_entries(za, 0); ++i) names.push_back(zip_get_name(za, i, 0));
  zip_discard(za);
  std::map<std::string, std::string> out;
  for (const auto& n : names)
    if (n.back() != '/') out[n] = read_entry(archive, n);
  return out;
}

struct CliResult {
  int status = -1;
  std::string output;
};
CliResult run_cli(const std::string& args) {
  CliResult r;
  FILE* p = popen((testing::aeroblocks_binary() + " " + args + " 2>&1").c_str(), "r");
  std::array<char, 4096> buf;
  std::size_t n;
  while ((n = fread(buf.data(), 1, buf.size(), p)) > 0) r.output.append(buf.data(), n);
  const int st = pclose(p);
  r.status = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  return r;
}

std::string quoted(const fs::path& p) { return "'" + p.string() + "'"; }

TEST(FmiRoundTrip, ExportedPlantSteppedByFmiCosimGivesTheBitsOfTheDiagramInProcess) {
  const fs::path dir = prepared_folder("roundtrip");
  const auto reference = simulate_file(dir / "reference.json");
  const auto imported = simulate_file(dir / "import.json");
  ASSERT_TRUE(reference.ok) << reference.error;
  ASSERT_TRUE(imported.ok) << imported.error;
  ASSERT_EQ(reference.rows(), 401u);
  ASSERT_EQ(imported.rows(), reference.rows());
  // Not a trivial signal: the plant (gain 4/4 = 1 at DC, resonance at 2 rad/s) answers the
  // 1.5 Hz sine with a response of about 0.2.
  const auto y = reference.series("y");
  EXPECT_GT(*std::max_element(y.begin(), y.end()), 0.1);
  EXPECT_EQ(imported.data, reference.data);  // every bit of every row
}

TEST(FmiRoundTrip, AParameterSetByTheImporterIsTheDiagramParameterOverride) {
  const fs::path dir = prepared_folder("parameter");
  const auto reference = simulate_file(dir / "reference.json", {{"gain", "8"}});
  const auto imported = simulate_file(dir / "import.json", {{"fmu.parameters", "{\"gain\": 8}"}});
  ASSERT_TRUE(imported.ok) << imported.error;
  EXPECT_EQ(imported.data, reference.data);
  const auto four = simulate_file(dir / "reference.json");
  EXPECT_NE(four.data, reference.data);
}

TEST(FmiRoundTrip, TwoFmusLoadSideBySideInOneProcess) {
  const fs::path dir = prepared_folder("two");
  fs::copy_file(dir / "plant.fmu", dir / "plant_b.fmu", fs::copy_options::overwrite_existing);
  auto doc = read_text(dir / "import.json");
  // A second fmi.cosim on the copy, with another gain: each library keeps its own runtime.
  const std::string second =
      R"({"id": "fmu_b", "type": "fmi.cosim", "sample_time": {"period": 0.005},
     "params": {"fmu": "plant_b.fmu", "inputs": ["u.y"], "outputs": ["plant.y"], "parameters": {"gain": 8}}},
    {"id": "fmu", )";
  doc.replace(doc.find("{\"id\": \"fmu\", "), std::string("{\"id\": \"fmu\", ").size(), second);
  doc.replace(doc.find("\"links\": ["), std::string("\"links\": [").size(), "\"links\": [{\"from\": \"src.y\", \"to\": \"fmu_b.u\"}, ");
  doc.replace(doc.find("\"record\": ["), std::string("\"record\": [").size(), "\"record\": [{\"signal\": \"fmu_b.y\", \"name\": \"y8\"}, ");
  std::ofstream(dir / "two.json") << doc;
  const auto both = simulate_file(dir / "two.json");
  ASSERT_TRUE(both.ok) << both.error;
  EXPECT_EQ(both.series("y"), simulate_file(dir / "reference.json").series("y"));
  EXPECT_EQ(both.series("y8"), simulate_file(dir / "reference.json", {{"gain", "8"}}).series("y"));
}

TEST(FmiRoundTrip, TheComposedBactDigitalLoopWithItsSuperblockFilesGivesTheInProcessBits) {
  // The BACT digital PI loop built from library superblocks (two body files beside the diagram,
  // copied into resources/), the shipped "reference": "bact" data, saturation events: its
  // closed-loop h and theta, read from the FMU at each 5 ms step, against the diagram in process.
  const fs::path dir = scratch_path("composed");
  fs::create_directories(dir);
  const fs::path diagram = testing::source_dir() + "/diagrams/bact_digital_pi_composed.json";
  ExportOptions o;
  o.diagram = diagram;
  o.output = dir / "composed.fmu";
  o.outputs = {"wing.q"};
  const auto summary = export_fmu(o);
  EXPECT_EQ(summary.inputs, 0);
  EXPECT_EQ(summary.outputs, 2);
  const auto entries = entries_of(dir / "composed.fmu");
  EXPECT_EQ(entries.count("resources/library/bact_sensor_chain.json"), 1u);
  std::ofstream(dir / "import.json") << R"({"format": "aeroblocks/1", "name": "composed_import", "time": {"start": 0, "stop": 1},
    "blocks": [{"id": "fmu", "type": "fmi.cosim", "sample_time": {"period": 0.005},
                "params": {"fmu": "composed.fmu", "outputs": ["wing.q[1]", "wing.q[2]"]}}],
    "links": [], "record": [{"signal": "fmu.y", "name": ["h", "theta"]}], "output": {"period": 0.005}})";
  const auto imported = simulate_file(dir / "import.json");
  const auto reference = simulate_file(diagram, {{"time.stop", "1"}, {"output.period", "0.005"}});
  ASSERT_TRUE(imported.ok) << imported.error;
  ASSERT_TRUE(reference.ok) << reference.error;
  ASSERT_EQ(imported.rows(), 201u);
  ASSERT_EQ(reference.rows(), imported.rows());
  EXPECT_EQ(imported.series("h"), reference.series("h"));
  EXPECT_EQ(imported.series("theta"), reference.series("theta"));
  EXPECT_GT(std::abs(reference.series("theta").back()), 1e-3);  // the loop is doing something
}

TEST(FmiExport, TheLibraryExportsOnlyFmi2Functions) {
  void* lib = dlopen(builtin_slave_library().c_str(), RTLD_NOW | RTLD_LOCAL);
  ASSERT_NE(lib, nullptr) << dlerror();
  EXPECT_NE(dlsym(lib, "fmi2DoStep"), nullptr);
  EXPECT_NE(dlsym(lib, "fmi2GetTypesPlatform"), nullptr);
  dlclose(lib);
  // The dynamic symbol table, read by nm: nothing defined there but fmi2*.
  FILE* p = popen(("nm -D --defined-only " + quoted(builtin_slave_library())).c_str(), "r");
  ASSERT_NE(p, nullptr);
  char line[1024];
  int fmi2 = 0;
  std::string others;
  while (std::fgets(line, sizeof line, p)) {
    std::string name = line;
    name = name.substr(name.rfind(' ') + 1);
    name.pop_back();
    if (name.rfind("fmi2", 0) == 0) ++fmi2;
    else others += name + " ";
  }
  pclose(p);
  EXPECT_EQ(others, "");
  EXPECT_EQ(fmi2, 34);  // every function of FMI 2.0 co-simulation and the common ones
}

TEST(FmiExport, ModelDescriptionDeclaresTheChosenVariables) {
  const fs::path dir = prepared_folder("description");
  const auto xml = read_entry(dir / "plant.fmu", "modelDescription.xml");
  const auto md = parse_model_description(xml, {});
  EXPECT_EQ(md.fmi_version, "2.0");
  EXPECT_EQ(md.model_identifier, "fmi_plant");
  ASSERT_EQ(md.variables.size(), 3u);
  EXPECT_EQ(md.variables[0].name, "u.y");
  EXPECT_EQ(md.variables[0].causality, "input");
  EXPECT_EQ(md.variables[1].name, "plant.y");
  EXPECT_EQ(md.variables[1].causality, "output");
  EXPECT_EQ(md.variables[2].name, "gain");
  EXPECT_EQ(md.variables[2].causality, "parameter");
  EXPECT_EQ(md.variables[2].start, 4.0);
  EXPECT_NE(xml.find("<Outputs>"), std::string::npos);
  EXPECT_NE(xml.find("<Unknown index=\"2\""), std::string::npos);
  EXPECT_EQ(md.default_step, 0.005);
  // A different diagram, a different guid.
  ExportOptions o;
  o.diagram = dir / "plant.json";
  o.output = dir / "plant_no_param.fmu";
  const auto other = export_fmu(o);
  EXPECT_NE(other.guid, md.guid);
}

TEST(FmiExport, AnInputThatIsNotAnFmiInputBlockIsRefusedWithExit2) {
  const fs::path dir = prepared_folder("bad_export");
  const auto r = run_cli("export-fmu " + quoted(dir / "plant.json") + " -o " + quoted(dir / "x.fmu") + " --input plant.y");
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("block 'plant'"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("--input"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("fmi.input"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(dir / "x.fmu"));
  const auto p = run_cli("export-fmu " + quoted(dir / "plant.json") + " -o " + quoted(dir / "x.fmu") + " --param gian");
  EXPECT_EQ(p.status, 2) << p.output;
  EXPECT_NE(p.output.find("did you mean 'gain'"), std::string::npos) << p.output;
}

// The C API's state machine: calls out of order fail with a logged message, not a crash.
std::string g_logged;
void test_logger(fmi2ComponentEnvironment, fmi2String, fmi2Status, fmi2String, fmi2String message, ...) {
  g_logged = message ? message : "";
}
std::string g_last_arg;
void formatting_logger(fmi2ComponentEnvironment, fmi2String, fmi2Status, fmi2String, fmi2String message, ...) {
  va_list args;
  va_start(args, message);
  char text[1024];
  std::vsnprintf(text, sizeof text, message, args);
  va_end(args);
  g_last_arg = text;
}

TEST(FmiSlave, CallsOutOfOrderReturnFmi2ErrorWithAMessage) {
  const fs::path dir = prepared_folder("state_machine");
  LoadedFmu fmu(dir / "plant.fmu", {});
  const auto& f = fmu.functions();
  fmi2CallbackFunctions callbacks{&formatting_logger, nullptr, nullptr, nullptr, nullptr};
  EXPECT_EQ(f.Instantiate("x", fmi2ModelExchange, fmu.description().guid.c_str(), fmu.resource_uri().c_str(), &callbacks, 0, 0), nullptr);
  EXPECT_NE(g_last_arg.find("co-simulation only"), std::string::npos) << g_last_arg;
  EXPECT_EQ(f.Instantiate("x", fmi2CoSimulation, "{wrong}", fmu.resource_uri().c_str(), &callbacks, 0, 0), nullptr);
  EXPECT_NE(g_last_arg.find("guid"), std::string::npos) << g_last_arg;
  fmi2Component c = f.Instantiate("x", fmi2CoSimulation, fmu.description().guid.c_str(), fmu.resource_uri().c_str(), &callbacks, 0, 0);
  ASSERT_NE(c, nullptr) << g_last_arg;
  EXPECT_EQ(f.DoStep(c, 0.0, 0.005, fmi2True), fmi2Error);
  EXPECT_NE(g_last_arg.find("fmi2DoStep: not in step mode"), std::string::npos) << g_last_arg;
  EXPECT_EQ(f.SetupExperiment(c, fmi2False, 0, 0, fmi2True, 1.0), fmi2OK);
  EXPECT_EQ(f.EnterInitializationMode(c), fmi2OK);
  EXPECT_EQ(f.ExitInitializationMode(c), fmi2OK);
  const fmi2ValueReference u = 0, y = 1, gain = 2;
  const double one = 1.0;
  EXPECT_EQ(f.SetReal(c, &gain, 1, &one), fmi2Error);  // fixed after initialization
  EXPECT_NE(g_last_arg.find("fixed"), std::string::npos) << g_last_arg;
  EXPECT_EQ(f.SetReal(c, &u, 1, &one), fmi2OK);
  EXPECT_EQ(f.DoStep(c, 0.1, 0.005, fmi2True), fmi2Error);  // not the FMU's time
  EXPECT_NE(g_last_arg.find("not the FMU's time"), std::string::npos) << g_last_arg;
  // A unit step held for 1 s through 4/(s^2 + 0.4 s + 4): y(1) = 1 - e^(-0.2) (cos(w t) +
  // 0.2/w sin(w t)), w = sqrt(3.96) (the analytic step response).
  for (int k = 0; k < 200; ++k) ASSERT_EQ(f.DoStep(c, k * 0.005, 0.005, fmi2True), fmi2OK) << g_last_arg;
  double out = 0;
  EXPECT_EQ(f.GetReal(c, &y, 1, &out), fmi2OK);
  const double w = std::sqrt(3.96);
  EXPECT_NEAR(out, 1 - std::exp(-0.2) * (std::cos(w) + 0.2 / w * std::sin(w)), 1e-6);
  EXPECT_EQ(f.DoStep(c, 1.0, 0.005, fmi2True), fmi2Error);  // past the stop time
  EXPECT_EQ(f.Reset(c), fmi2OK);
  EXPECT_EQ(f.GetReal(c, &gain, 1, &out), fmi2OK);
  EXPECT_EQ(out, 4.0);
  EXPECT_EQ(f.Terminate(c), fmi2OK);
  f.FreeInstance(c);
}

TEST(FmiSlave, SteppingAllocatesNothing) {
  const fs::path dir = prepared_folder("allocation");
  LoadedFmu fmu(dir / "plant.fmu", {});
  const auto& f = fmu.functions();
  fmi2CallbackFunctions callbacks{&test_logger, nullptr, nullptr, nullptr, nullptr};
  fmi2Component c = f.Instantiate("x", fmi2CoSimulation, fmu.description().guid.c_str(), fmu.resource_uri().c_str(), &callbacks, 0, 0);
  ASSERT_NE(c, nullptr);
  f.SetupExperiment(c, fmi2False, 0, 0, fmi2True, 10.0);
  f.EnterInitializationMode(c);
  f.ExitInitializationMode(c);
  const fmi2ValueReference u = 0, y = 1;
  double out = 0;
  for (int k = 0; k < 10; ++k) f.DoStep(c, k * 0.005, 0.005, fmi2True);
  testing::start_counting_allocations();
  for (int k = 10; k < 1000; ++k) {
    const double in = std::sin(k * 0.01);
    f.SetReal(c, &u, 1, &in);
    f.DoStep(c, k * 0.005, 0.005, fmi2True);
    f.GetReal(c, &y, 1, &out);
  }
  EXPECT_EQ(testing::stop_counting_allocations(), 0);
  f.FreeInstance(c);
}

// FMUs that break the standard, made by hand from the exported one.
class BadFmu : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = prepared_folder(::testing::UnitTest::GetInstance()->current_test_info()->name());
    entries_ = entries_of(dir_ / "plant.fmu");
    xml_ = entries_["modelDescription.xml"];
  }
  // Writes bad.fmu from entries_ and runs import.json on it; returns the CLI's result.
  CliResult run_bad() {
    write_zip(dir_ / "bad.fmu", entries_);
    return run_cli("run " + quoted(dir_ / "import.json") + " --set fmu.fmu=bad.fmu --no-plot --out " + quoted(dir_ / "out.csv"));
  }
  void expect_refused(const CliResult& r, const std::string& what) {
    EXPECT_EQ(r.status, 2) << r.output;
    EXPECT_NE(r.output.find("import.json"), std::string::npos) << r.output;
    EXPECT_NE(r.output.find("block 'fmu'"), std::string::npos) << r.output;
    EXPECT_NE(r.output.find("field 'fmu'"), std::string::npos) << r.output;
    EXPECT_NE(r.output.find(what), std::string::npos) << r.output;
  }
  std::string replaced(std::string text, const std::string& from, const std::string& to) {
    const auto at = text.find(from);
    EXPECT_NE(at, std::string::npos) << from;
    return text.replace(at, from.size(), to);
  }
  fs::path dir_;
  std::map<std::string, std::string> entries_;
  std::string xml_;
};

TEST_F(BadFmu, TheExportedOneRuns) {
  const auto r = run_bad();
  EXPECT_EQ(r.status, 0) << r.output;
}

TEST_F(BadFmu, MalformedXmlIsRefused) {
  entries_["modelDescription.xml"] = xml_.substr(0, xml_.size() / 2);
  expect_refused(run_bad(), "modelDescription.xml: not well-formed XML");
}

TEST_F(BadFmu, AnotherFmiVersionIsRefused) {
  entries_["modelDescription.xml"] = replaced(xml_, "fmiVersion=\"2.0\"", "fmiVersion=\"1.0\"");
  expect_refused(run_bad(), "fmiVersion is \"1.0\", expected \"2.0\"");
}

TEST_F(BadFmu, ModelExchangeOnlyIsRefused) {
  entries_["modelDescription.xml"] = replaced(xml_, "<CoSimulation ", "<ModelExchange ");
  expect_refused(run_bad(), "a Model Exchange FMU");
}

TEST_F(BadFmu, AMissingLibraryIsRefused) {
  entries_.erase("binaries/linux64/fmi_plant.so");
  expect_refused(run_bad(), "has no binaries/linux64/fmi_plant.so");
}

TEST_F(BadFmu, MissingFunctionsAreRefused) {
  entries_["binaries/linux64/fmi_plant.so"] = read_text(FMI_STUB_MISSING);
  expect_refused(run_bad(), "lacks FMI 2.0 functions: fmi2DoStep");
}

TEST_F(BadFmu, AnUnknownVariableIsRefusedWithTheClosestNames) {
  const auto r = run_cli("run " + quoted(dir_ / "import.json") + " --set 'fmu.outputs=[\"plant.x\"]' --no-plot --out " + quoted(dir_ / "out.csv"));
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("field 'outputs'"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("no variable 'plant.x'"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("did you mean 'plant.y'"), std::string::npos) << r.output;
}

TEST_F(BadFmu, AFailingDoStepEndsTheRunWithExit1KeepingTheRowsSoFar) {
  entries_["binaries/linux64/fmi_plant.so"] = read_text(FMI_STUB_FAILING);
  const auto r = run_bad();
  EXPECT_EQ(r.status, 1) << r.output;
  EXPECT_NE(r.output.find("block 'fmu'"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("fmi2DoStep at t = 0.5 s returned fmi2Error: the stub's solver diverged at t = 0.5 s"), std::string::npos) << r.output;
  // The rows before the failing hit at 0.5 s: 0 .. 0.495 s at 5 ms. The stub's output is its
  // own time, so y = t on every row says the FMU's output at t_k is shown at t_k.
  const auto rows = read_csv(dir_ / "out.csv");
  ASSERT_EQ(rows.rows(), 100u);
  for (std::size_t k = 0; k < rows.rows(); ++k) ASSERT_NEAR(rows.at(k, 1), rows.at(k, 0), 1e-12) << "row " << k;
}

}  // namespace
}  // namespace aeroblocks::fmi
