// Writes the co-simulation harness's seeds into the folder given (fuzz/corpus/cosim/): whole
// client streams built as cosim::RemoteBlock builds them (HELLO with this version's parameter
// hash, STEP frames, SHUTDOWN) for a feedthrough block, a discrete block with updates and a
// block with reference data, and the hostile streams of tests/cosim/hostile_client_test.cc
// (garbage, a 0xFFFFFFFF length, a wrong version, a truncated HELLO, huge widths, a path as
// reference). Run again when the protocol or a seeded block's parameters change.
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "cosim/protocol.h"
#include "runtime/core/build_paths.h"
#include "runtime/core/params.h"
#include "runtime/core/registry.h"
#include "runtime/sim/standalone_block.h"

namespace {

using namespace aeroblocks;
using namespace aeroblocks::cosim;
using json = nlohmann::json;
using Bytes = std::vector<std::uint8_t>;

ParamEnvironment environment() {
  ParamEnvironment env;
  env.data_dirs = {builtin_data_dir()};
  env.data_dirs_only = true;
  env.file = "<seed>";
  return env;
}

// The HELLO body RemoteBlock::initialize sends for this block.
json hello_body(const std::string& type, const json& params, const std::vector<int>& input_widths,
                std::optional<SampleTime> given = std::nullopt) {
  const double tick = kDefaultTickSeconds;
  const auto* entry = BlockRegistry::global().find(type);
  const json resolved = Params(entry->schema.params, params, environment(), "seed").resolved();
  auto block = instantiate_block(type, params, environment(), "seed", given);
  const json declared = sample_time_to_json(block->sample_time(), tick);
  resolve_input_widths(*block, input_widths);
  std::vector<int> outputs;
  for (const auto& o : block->outputs_decl()) outputs.push_back(o.width);
  return {{"block_id", "seed"},
          {"type", type},
          {"file", "<seed>"},
          {"params", resolved},
          {"param_hash", parameter_hash(resolved)},
          {"tick", tick},
          {"timeout_s", 2.0},
          {"sample_time_given", given ? sample_time_to_json(*given, tick) : json()},
          {"declared_sample_time", declared},
          {"sample_time", sample_time_to_json(block->sample_time(), tick)},
          {"input_widths", input_widths},
          {"output_widths", outputs},
          {"discrete_states", block->num_discrete_states()},
          {"modes", block->num_modes()}};
}

void append(Bytes& out, const Bytes& frame) { out.insert(out.end(), frame.begin(), frame.end()); }

// A STEP as RemoteBlock sends it: [update time, tick, inputs] when `update`, then the inputs to
// evaluate at.
Bytes step(std::uint64_t seq, std::uint64_t step_after, double t, std::size_t nu, bool update, bool evaluate) {
  Bytes payload((update ? 16 + 8 * nu : 0) + (evaluate ? 8 * nu : 0));
  std::uint8_t* p = payload.data();
  const std::int64_t tick = to_ticks(t, kDefaultTickSeconds);
  if (update) {
    put_f64(p, t);
    put_i64(p + 8, tick);
    for (std::size_t i = 0; i < nu; ++i) put_f64(p + 16 + 8 * i, 0.5 + static_cast<double>(i));
    p += 16 + 8 * nu;
  }
  if (evaluate) {
    for (std::size_t i = 0; i < nu; ++i) put_f64(p + 8 * i, -1.0 - static_cast<double>(i));
  }
  FrameHeader h;
  h.type = static_cast<std::uint16_t>(MessageType::kStep);
  h.flags = static_cast<std::uint16_t>((update ? kFlagHasUpdate : 0) | (evaluate ? kFlagEvaluate : 0));
  h.seq = seq;
  h.step = step_after;
  h.tick = tick;
  h.time = t;
  return encode_frame(h, payload.data(), payload.size());
}

Bytes shutdown(std::uint64_t seq) {
  FrameHeader h;
  h.type = static_cast<std::uint16_t>(MessageType::kShutdown);
  h.seq = seq;
  return encode_frame(h, nullptr, 0);
}

Bytes hello(const json& body, std::uint32_t version = kProtocolVersion) {
  return encode_handshake(MessageType::kHello, version, body);
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: %s CORPUS_DIR (fuzz/corpus/cosim)\n", argv[0]);
    return 2;
  }
  const std::filesystem::path dir = argv[1];
  std::filesystem::create_directories(dir);
  auto write = [&](const std::string& name, const Bytes& bytes) {
    std::ofstream(dir / name, std::ios::binary).write(reinterpret_cast<const char*>(bytes.data()), bytes.size());
  };

  // Whole sessions.
  {
    Bytes s = hello(hello_body("math.gain", {{"k", 4.0}}, {2}));
    append(s, step(1, 0, 0.0, 2, false, true));
    append(s, step(2, 0, 0.001, 2, false, true));
    append(s, shutdown(3));
    write("session_gain.bin", s);
  }
  {
    Bytes s = hello(hello_body("discrete.unit_delay", {{"x0", 1.5}}, {1}, SampleTime::discrete(0.005)));
    append(s, step(1, 0, 0.0, 1, false, true));
    append(s, step(2, 1, 0.005, 1, true, true));
    append(s, step(3, 2, 0.010, 1, true, false));
    append(s, shutdown(4));
    write("session_unit_delay.bin", s);
  }
  {
    Bytes s = hello(hello_body("aeroservo.quasi_steady_aero", {{"reference", "bact"}, {"V", 114.0}}, {2, 2, 3}));
    append(s, step(1, 0, 0.0, 7, false, true));
    append(s, shutdown(2));
    write("session_quasi_steady_aero.bin", s);
  }
  // Hostile clients.
  const json good = hello_body("math.gain", {{"k", 4.0}}, {2});
  write("garbage.bin", Bytes{'G', 'E', 'T', ' ', '/', ' ', 'H', 'T', 'T', 'P', '/', '1', '.', '1', '\r', '\n', '\r', '\n'});
  {
    Bytes h(kHeaderSize, 0);
    FrameHeader claim;
    claim.type = static_cast<std::uint16_t>(MessageType::kHello);
    encode_header(claim, h.data());
    put_u32(h.data(), 0xFFFFFFFFu);
    write("length_ffffffff.bin", h);
    put_u32(h.data(), 64u << 20);
    write("length_64mib.bin", h);
  }
  write("wrong_version.bin", hello(good, kProtocolVersion + 7));
  {
    const Bytes full = hello(good);
    write("truncated_hello.bin", Bytes(full.begin(), full.begin() + static_cast<long>(full.size() / 2)));
  }
  write("step_before_hello.bin", step(1, 0, 0.0, 2, false, true));
  {
    json wide = good;
    wide["input_widths"] = {50000000};
    write("huge_width.bin", hello(wide));
  }
  {
    json path = hello_body("aeroservo.quasi_steady_aero", {{"reference", "bact"}, {"V", 114.0}}, {2, 2, 3});
    path["params"]["reference"] = "/etc/passwd";
    write("reference_path.bin", hello(path));
  }
  {
    Bytes s = hello(good);
    append(s, encode_error(ErrorKind::kRun, "the client gives up"));
    write("client_error.bin", s);
  }
  {
    Bytes s = hello(good);
    append(s, step(5, 0, 0.0, 2, false, true));  // out of sequence
    write("out_of_sequence.bin", s);
  }
  std::printf("seeds written to %s\n", dir.c_str());
  return 0;
}
