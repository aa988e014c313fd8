// A whole superblock served remotely (cosim/remote_superblock.*): the BACT digital PI loop
// superblock in a server gives the CSV of the same diagram in process bit for bit, one
// exchange per sample hit; bodies the protocol cannot carry (continuous states inside, two
// rates) are refused while compiling, before anything connects; a missing server, and a body
// naming a data file by path, end the run with their messages.
#include <gtest/gtest.h>

#include <sys/wait.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <regex>

#include "runtime/core/errors.h"
#include "runtime/graph/compiler.h"
#include "runtime/graph/diagram_spec.h"
#include "runtime/sim/simulator.h"
#include "tests/cosim/cosim_test_support.h"
#include "runtime/graph/superblock.h"
#include "tests/support/allocation_counter.h"
#include "tests/support/paths.h"
#include "tests/support/scratch.h"

namespace aeroblocks::cosim {
namespace {

namespace fs = std::filesystem;
using json = nlohmann::ordered_json;
using testing::ServerThread;

std::string diagrams_dir() { return ::aeroblocks::testing::source_dir() + "/diagrams"; }

// The composed BACT loop, 0.5 s, its library bodies named by absolute path (the copy is
// written elsewhere), without the record that reaches inside the loop (a remote superblock
// shows only its ports).
json composed_bact() {
  std::ifstream in(diagrams_dir() + "/bact_digital_pi_composed.json");
  json doc = json::parse(in);
  doc["time"]["stop"] = 0.5;
  for (auto& b : doc["blocks"])
    if (b["type"] == "superblock") b["diagram"] = diagrams_dir() + "/" + b["diagram"].get<std::string>();
  json records = json::array();
  for (const auto& r : doc["record"])
    if (r["signal"] != "loop.pseudo.qdot") records.push_back(r);
  doc["record"] = records;
  return doc;
}

json& block_of(json& doc, const std::string& id) {
  for (auto& b : doc["blocks"])
    if (b["id"] == id) return b;
  throw std::invalid_argument("no block " + id);
}

fs::path write(const json& doc, const std::string& name) {
  const fs::path path = ::aeroblocks::testing::scratch_path(name);
  std::ofstream(path) << doc.dump(1);
  return path;
}

std::string slurp(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

// A port nothing listens on: a server that is listed but gone.
int unused_port() {
  ServerThread server;
  return server.port();
}

// The InputError of compiling `doc` (which names a remote superblock), "" if none.
std::string compile_error(const json& doc) {
  install_remote_blocks();
  try {
    compile_diagram(parse_diagram(doc, "test.json"));
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

// One superblock "sb" with the given inline body blocks and links, served at `port`.
json one_superblock(const json& body_blocks, const json& body_links, const json& inputs, const json& outputs,
                    int port) {
  json body = {{"inputs", inputs}, {"outputs", outputs}, {"blocks", body_blocks}, {"links", body_links}};
  json doc = {{"format", "aeroblocks/1"},
              {"time", {{"start", 0}, {"stop", 0.1}}},
              {"blocks",
               {{{"id", "src"}, {"type", "source.sine"}, {"params", {{"amplitude", 1.0}, {"frequency", 2.0}}}},
                {{"id", "sb"}, {"type", "superblock"}, {"diagram", body},
                 {"remote", {{"host", "127.0.0.1"}, {"port", port}, {"timeout_s", 5}}}}}},
              {"links", {{{"from", "src.y"}, {"to", "sb.u"}}}},
              {"record", {{{"signal", "sb.y"}}}}};
  return doc;
}

TEST(RemoteSuperblock, TheBactDigitalLoopServedRemotelyGivesTheInProcessCsvBits) {
  install_remote_blocks();
  json doc = composed_bact();
  const SimulationResult in_process = simulate_file(write(doc, "sb_local.json"));
  ASSERT_TRUE(in_process.ok) << in_process.error;
  write_csv(in_process, ::aeroblocks::testing::scratch_path("sb_local.csv"));

  ServerThread server;
  block_of(doc, "loop")["remote"] = {{"host", "127.0.0.1"}, {"port", server.port()}, {"timeout_s", 10}};
  const SimulationResult remote = simulate_file(write(doc, "sb_remote.json"));
  ASSERT_TRUE(remote.ok) << remote.error;
  write_csv(remote, ::aeroblocks::testing::scratch_path("sb_remote.csv"));

  // The CSV files are the same bytes (every number printed so that it reads back exactly).
  const std::string a = slurp(::aeroblocks::testing::scratch_path("sb_local.csv"));
  const std::string b = slurp(::aeroblocks::testing::scratch_path("sb_remote.csv"));
  ASSERT_GT(a.size(), 1000u);
  EXPECT_TRUE(a == b) << "the remote superblock's CSV differs from the in-process one";
  EXPECT_EQ(in_process.stats.sample_hits, remote.stats.sample_hits);
  EXPECT_EQ(in_process.stats.rhs_evaluations, remote.stats.rhs_evaluations);
  // The loop is closed and active (the flap command moves), so the identity is not trivial.
  const auto cmd = remote.series("delta_cmd");
  ASSERT_FALSE(cmd.empty());
  EXPECT_GT(*std::max_element(cmd.begin(), cmd.end()) - *std::min_element(cmd.begin(), cmd.end()), 1e-4);

  // The server hosted the body as one block, exchanged once per hit of its 5 ms rate.
  EXPECT_NE(server.wait_for_log("hosting block 'loop' (cosim.superblock)"), "");
  static const std::regex ended("ended cleanly after ([0-9]+) requests");
  std::smatch m;
  const std::string line = server.wait_for_log("ended cleanly");
  ASSERT_TRUE(std::regex_search(line, m, ended)) << line;
  const long requests = std::stol(m[1]);
  EXPECT_GE(requests, 101);  // 0.5 s at 5 ms: hits 0, 5 ms, ..., 500 ms
  EXPECT_LE(requests, 102);
  std::cout << "in process " << in_process.stats.wall_seconds << " s, remote superblock " << remote.stats.wall_seconds
            << " s, " << requests << " requests for " << remote.stats.sample_hits << " hits\n";
}

TEST(RemoteSuperblock, ContinuousStatesInsideAreRefusedBeforeConnecting) {
  // Nothing listens at the port: a refusal that came after connecting would be a connection error.
  const json doc = one_superblock({{{"id", "integ"}, {"type", "continuous.integrator"}}}, json::array(),
                                  {{"u", "integ.u"}}, {{"y", "integ.y"}}, unused_port());
  const std::string error = compile_error(doc);
  EXPECT_NE(error.find("block 'sb'"), std::string::npos) << error;
  EXPECT_NE(error.find("field 'remote'"), std::string::npos) << error;
  EXPECT_NE(error.find("superblock 'sb' cannot run remotely: its block 'sb.integ': it has continuous states"),
            std::string::npos)
      << error;
  EXPECT_NE(error.find("remove \"remote\" from the superblock"), std::string::npos) << error;
}

// Through the command: exit 2 with the message, and the server never hears of it.
TEST(RemoteSuperblock, TheCommandRefusesContinuousStatesInsideWithExit2AndNoSession) {
  ServerThread server;
  const json doc = one_superblock({{{"id", "integ"}, {"type", "continuous.integrator"}}}, json::array(),
                                  {{"u", "integ.u"}}, {{"y", "integ.y"}}, server.port());
  const fs::path diagram = write(doc, "sb_continuous.json");
  const fs::path err = ::aeroblocks::testing::scratch_path("sb_continuous.err");
  const std::string cmd = ::aeroblocks::testing::aeroblocks_binary() + " run " + diagram.string() + " --no-plot --out " +
                          ::aeroblocks::testing::scratch_path("sb_continuous.csv").string() + " >/dev/null 2>" + err.string();
  const int status = std::system(cmd.c_str());
  const std::string text = slurp(err);
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 2) << text;
  EXPECT_NE(text.find("sb_continuous.json: block 'sb': field 'remote': superblock 'sb' cannot run remotely: its block "
                      "'sb.integ': it has continuous states"),
            std::string::npos)
      << text;
  for (const auto& line : server.log()) EXPECT_EQ(line.find("connected"), std::string::npos) << line;
}

TEST(RemoteSuperblock, TwoRatesInsideAreRefusedBeforeConnecting) {
  const json doc = one_superblock({{{"id", "fast"}, {"type", "discrete.zoh"}, {"sample_time", {{"period", 0.01}}}},
                                   {{"id", "slow"}, {"type", "discrete.zoh"}, {"sample_time", {{"period", 0.02}}}}},
                                  {{{"from", "fast.y"}, {"to", "slow.u"}}}, {{"u", "fast.u"}}, {{"y", "slow.y"}},
                                  unused_port());
  const std::string error = compile_error(doc);
  EXPECT_NE(error.find("superblock 'sb' cannot run remotely: its block 'sb.slow': the body has 2 discrete rates: "
                       "this block's period 0.02 s, that of block 'sb.fast' 0.01 s"),
            std::string::npos)
      << error;
  EXPECT_NE(error.find("give its blocks one sample_time"), std::string::npos) << error;
}

// Flattened, a gain reading the superblock's input would run at the input's (continuous) rate;
// served, it would be held between the body's hits: refused.
TEST(RemoteSuperblock, AStatelessBlockReadingAnInputBesideTheDiscreteRateIsRefused) {
  const json doc = one_superblock({{{"id", "k"}, {"type", "math.gain"}, {"params", {{"k", 2.0}}}},
                                   {{"id", "hold"}, {"type", "discrete.zoh"}, {"sample_time", {{"period", 0.01}}}}},
                                  json::array(), {{"u", json::array({"k.u", "hold.u"})}},
                                  {{"y", "k.y"}, {"held", "hold.y"}}, unused_port());
  const std::string error = compile_error(doc);
  EXPECT_NE(error.find("superblock 'sb' cannot run remotely: its block 'sb.k': it reads an input port of the "
                       "superblock without a discrete block between"),
            std::string::npos)
      << error;
  EXPECT_NE(error.find("sample the input first (discrete.zoh)"), std::string::npos) << error;
}

TEST(RemoteSuperblock, AMissingServerEndsTheRunNamingTheSuperblockAndTheAddress) {
  install_remote_blocks();
  const int port = unused_port();
  const json doc = one_superblock({{{"id", "hold"}, {"type", "discrete.zoh"}, {"sample_time", {{"period", 0.01}}}}},
                                  json::array(), {{"u", "hold.u"}}, {{"y", "hold.y"}}, port);
  const SimulationResult r = simulate_file(write(doc, "sb_no_server.json"));
  ASSERT_FALSE(r.ok);
  const std::string where = "127.0.0.1:" + std::to_string(port);
  EXPECT_NE(r.error.find("block 'sb' (cosim.superblock on " + where + ")"), std::string::npos) << r.error;
  EXPECT_NE(r.error.find("cannot connect to " + where), std::string::npos) << r.error;
}

TEST(RemoteSuperblock, ARecordInsideARemoteSuperblockIsRefused) {
  json doc = composed_bact();
  doc["record"].push_back({{"signal", "loop.pseudo.qdot"}});
  block_of(doc, "loop")["remote"] = {{"host", "127.0.0.1"}, {"port", unused_port()}};
  const std::string error = compile_error(doc);
  EXPECT_NE(error.find("block 'loop'"), std::string::npos) << error;
  EXPECT_NE(error.find("only its output ports can be recorded, not \"loop.pseudo.qdot\""), std::string::npos) << error;
}

// The data-directory rule holds for the blocks of a body: a path sent by the client is not
// opened by the server (the client itself may read it).
TEST(RemoteSuperblock, TheServerOpensNoDataPathNamedInsideABody) {
  install_remote_blocks();
  json doc = composed_bact();
  doc["time"]["stop"] = 0.01;
  const std::string path = diagrams_dir() + "/data/bact.json";
  ASSERT_TRUE(fs::is_regular_file(path));
  // Inline the loop's body with the PI block's reference given as a path.
  std::ifstream in(diagrams_dir() + "/library/digital_pi_loop.json");
  json body = json::parse(in);
  for (auto& b : body["blocks"])
    if (b["id"] == "pi") b["params"]["reference"] = path;
  block_of(doc, "loop")["diagram"] = body;
  ASSERT_TRUE(simulate_file(write(doc, "sb_path_local.json")).ok);  // in process the path is fine

  ServerThread server;
  block_of(doc, "loop")["remote"] = {{"host", "127.0.0.1"}, {"port", server.port()}, {"timeout_s", 5}};
  std::string error;
  try {
    const SimulationResult r = simulate_file(write(doc, "sb_path_remote.json"));
    error = r.ok ? "" : r.error;
  } catch (const InputError& e) {
    error = e.what();
  }
  EXPECT_NE(error.find("rejected the block"), std::string::npos) << error;
  EXPECT_NE(error.find("its block 'loop.pi': reference data '" + path + "' is not available on this server"),
            std::string::npos)
      << error;
}

// The same for a free-text parameter that names a file (the CFD block's airfoil): the client
// reads its own file, the server refuses the path (a hand-driven proxy, as the compiler makes).
TEST(RemoteSuperblock, TheServerOpensNoAirfoilPathNamedInsideABody) {
  install_remote_blocks();
  // A NACA 0012 in Selig format (trailing edge, upper surface, leading edge, lower surface).
  const fs::path foil = ::aeroblocks::testing::scratch_path("sb_naca0012.dat");
  {
    std::ofstream out(foil);
    out << "NACA 0012\n";
    const int n = 40;
    for (int side = 0; side < 2; ++side) {
      for (int i = 0; i <= n; ++i) {
        if (side == 1 && i == 0) continue;
        const double beta = M_PI * (side == 0 ? n - i : i) / n;
        const double x = 0.5 * (1.0 - std::cos(beta));
        const double y = 0.6 * (0.2969 * std::sqrt(x) - 0.1260 * x - 0.3516 * x * x + 0.2843 * x * x * x - 0.1036 * x * x * x * x);
        out << x << " " << (side == 0 ? y : -y) << "\n";
      }
    }
  }
  const json body = {{"inputs", {{"q", "cfd.q"}, {"qdot", "cfd.qdot"}, {"flap", "cfd.flap"}}},
                     {"outputs", {{"Q", "cfd.Q"}}},
                     {"blocks", {{{"id", "cfd"}, {"type", "aero.cfd_euler2d"},
                                  {"params", {{"reference", "bact"}, {"V", 100.0}, {"dt", 0.005}, {"airfoil", foil.string()}, {"ni", 64},
                                              {"nj", 16}, {"multigrid_levels", 3}, {"threads", 1}}}}}}};
  ServerThread server;
  auto remote = testing::make_remote(kRemoteSuperblockType, {{"body", body.dump()}}, {2, 2, 3}, server.port());
  std::string error;
  try {
    remote->initialize();
  } catch (const InputError& e) {
    error = e.what();
  }
  EXPECT_NE(error.find("rejected the block"), std::string::npos) << error;
  EXPECT_NE(error.find("its block 'remote_under_test.cfd': data file '" + foil.string() + "' is not available on this server"),
            std::string::npos)
      << error;
  remote->finish();
}

// Reference data that differ between the sides (the server's bact.json puts the leading-edge
// accelerometer elsewhere, which the loop's pseudo-integrator reads) are caught in the handshake.
TEST(RemoteSuperblock, DifferentReferenceDataOnTheServerAreAHashMismatch) {
  install_remote_blocks();
  const fs::path dir = ::aeroblocks::testing::scratch_path("sb_other_data");
  fs::create_directories(dir);
  {
    std::ifstream in(diagrams_dir() + "/data/bact.json");
    json data = json::parse(in);
    data["sensors"]["x_leading_edge_accel"]["value"] = data["sensors"]["x_leading_edge_accel"]["value"].get<double>() - 0.01;
    std::ofstream(dir / "bact.json") << data.dump(1);
  }
  ServerOptions options;
  options.data_dirs = {dir};
  ServerThread server(options);
  json doc = composed_bact();
  doc["time"]["stop"] = 0.01;
  block_of(doc, "loop")["remote"] = {{"host", "127.0.0.1"}, {"port", server.port()}, {"timeout_s", 5}};
  const SimulationResult r = simulate_file(write(doc, "sb_other_data.json"));
  ASSERT_FALSE(r.ok);
  EXPECT_NE(r.error.find("block 'loop' (cosim.superblock on 127.0.0.1:"), std::string::npos) << r.error;
  EXPECT_NE(r.error.find("parameter hash mismatch: the superblock's inner parameters hash to"), std::string::npos) << r.error;

  // The same server data as the client's: no mismatch (the hash leaves the reference names out).
  ServerOptions same;
  same.data_dirs = {diagrams_dir() + "/data"};
  ServerThread good(same);
  block_of(doc, "loop")["remote"]["port"] = good.port();
  const SimulationResult ok = simulate_file(write(doc, "sb_same_data.json"));
  EXPECT_TRUE(ok.ok) << ok.error;
}

// The server steps a superblock's body without allocating, like a single block (and the
// client's proxy allocates nothing either).
TEST(RemoteSuperblock, StepsAreAllocationFree) {
  install_remote_blocks();
  ServerThread server;
  std::ifstream in(diagrams_dir() + "/library/digital_pi_loop.json");
  const std::string body((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  auto remote = testing::make_remote(kRemoteSuperblockType, {{"body", body}}, {2}, server.port());
  StandaloneBlock proxied(*remote);
  remote->initialize();
  auto step = [&](int k) {
    proxied.input(0)[0] = 0.1 * std::sin(0.3 * k);
    proxied.input(0)[1] = -0.2 * std::cos(0.2 * k);
    proxied.evaluate_outputs(k * 0.005, false);
    proxied.discrete_update(k * 0.005);
  };
  for (int k = 0; k < 5; ++k) step(k);  // warm up (Asio caches its handler memory)
  ::aeroblocks::testing::start_counting_allocations();
  for (int k = 5; k < 505; ++k) step(k);
  EXPECT_EQ(::aeroblocks::testing::stop_counting_allocations(), 0);  // neither the client nor the server thread allocated
  EXPECT_NE(proxied.output(0)[0], 0.0);  // the PI loop answered
  remote->finish();
}

}  // namespace
}  // namespace aeroblocks::cosim
