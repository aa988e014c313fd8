#include "cosim/protocol.h"

#include "runtime/core/errors.h"
#include "runtime/core/json_reader.h"

#include <cstdio>

namespace aeroblocks::cosim {

using json = nlohmann::json;

const char* to_string(MessageType type) {
  switch (type) {
    case MessageType::kHello: return "HELLO";
    case MessageType::kHelloAck: return "HELLO_ACK";
    case MessageType::kStep: return "STEP";
    case MessageType::kOutputs: return "OUTPUTS";
    case MessageType::kUpdated: return "UPDATED";
    case MessageType::kShutdown: return "SHUTDOWN";
    case MessageType::kBye: return "BYE";
    case MessageType::kError: return "ERROR";
  }
  return "?";
}

bool is_known(std::uint16_t type) { return type >= 1 && type <= 8; }

void encode_header(const FrameHeader& h, std::uint8_t* out) {
  put_u32(out + 0, h.length);
  put_u16(out + 4, h.type);
  put_u16(out + 6, h.flags);
  put_u64(out + 8, h.seq);
  put_u64(out + 16, h.step);
  put_i64(out + 24, h.tick);
  put_f64(out + 32, h.time);
}

FrameHeader decode_header(const std::uint8_t* in) {
  FrameHeader h;
  h.length = get_u32(in + 0);
  h.type = get_u16(in + 4);
  h.flags = get_u16(in + 6);
  h.seq = get_u64(in + 8);
  h.step = get_u64(in + 16);
  h.tick = get_i64(in + 24);
  h.time = get_f64(in + 32);
  return h;
}

std::string header_problem(const FrameHeader& h) {
  if (h.length < kHeaderSize - kLengthFieldSize) {
    return "frame length " + std::to_string(h.length) + " is shorter than the " +
           std::to_string(kHeaderSize - kLengthFieldSize) + "-byte header";
  }
  if (h.length > kMaxFrameLength) {
    return "frame length " + std::to_string(h.length) + " exceeds the limit of " +
           std::to_string(kMaxFrameLength) + " bytes";
  }
  if (!is_known(h.type)) return "unknown message type " + std::to_string(h.type);
  return {};
}

std::vector<std::uint8_t> encode_frame(FrameHeader header, const std::uint8_t* payload,
                                       std::size_t payload_size) {
  header.length = static_cast<std::uint32_t>(kHeaderSize - kLengthFieldSize + payload_size);
  std::vector<std::uint8_t> out(kHeaderSize + payload_size);
  encode_header(header, out.data());
  if (payload_size) std::memcpy(out.data() + kHeaderSize, payload, payload_size);
  return out;
}

std::vector<std::uint8_t> encode_handshake(MessageType type, std::uint32_t version,
                                           const json& body) {
  const std::string text = body.dump();
  std::vector<std::uint8_t> payload(sizeof(kMagic) + 4 + text.size());
  std::memcpy(payload.data(), kMagic, sizeof(kMagic));
  put_u32(payload.data() + sizeof(kMagic), version);
  std::memcpy(payload.data() + sizeof(kMagic) + 4, text.data(), text.size());
  FrameHeader h;
  h.type = static_cast<std::uint16_t>(type);
  return encode_frame(h, payload.data(), payload.size());
}

Handshake decode_handshake(const std::uint8_t* payload, std::size_t size) {
  if (size < sizeof(kMagic) + 4 || std::memcmp(payload, kMagic, sizeof(kMagic)) != 0) {
    throw ProtocolError("the handshake does not start with the aeroblocks magic bytes "
                        "(the peer is not an aeroblocks co-simulation peer)");
  }
  Handshake hs;
  hs.version = get_u32(payload + sizeof(kMagic));
  if (hs.version != kProtocolVersion) return hs;  // the caller reports the mismatch
  const char* text = reinterpret_cast<const char*>(payload + sizeof(kMagic) + 4);
  const std::string_view body(text, size - sizeof(kMagic) - 4);
  try {
    // The nesting bound of every JSON the program reads (the parser recurses per level).
    check_json_depth(body, "the handshake");
  } catch (const InputError& e) {
    throw ProtocolError(std::string("malformed handshake JSON: ") + e.what());
  }
  try {
    hs.body = json::parse(body);
  } catch (const json::exception& e) {
    throw ProtocolError(std::string("malformed handshake JSON: ") + e.what());
  }
  if (!hs.body.is_object()) throw ProtocolError("malformed handshake: expected a JSON object");
  return hs;
}

std::vector<std::uint8_t> encode_error(ErrorKind kind, std::string_view text) {
  std::vector<std::uint8_t> payload(2 + text.size());
  put_u16(payload.data(), static_cast<std::uint16_t>(kind));
  std::memcpy(payload.data() + 2, text.data(), text.size());
  FrameHeader h;
  h.type = static_cast<std::uint16_t>(MessageType::kError);
  return encode_frame(h, payload.data(), payload.size());
}

ErrorReport decode_error(const std::uint8_t* payload, std::size_t size) {
  ErrorReport r;
  if (size < 2) {
    r.kind = ErrorKind::kProtocol;
    r.text = "(an ERROR frame without a text)";
    return r;
  }
  const std::uint16_t kind = get_u16(payload);
  r.kind = (kind >= 1 && kind <= 3) ? static_cast<ErrorKind>(kind) : ErrorKind::kRun;
  r.text.assign(reinterpret_cast<const char*>(payload + 2), size - 2);
  return r;
}

std::uint64_t fnv1a64(std::string_view bytes) {
  std::uint64_t h = 0xcbf29ce484222325ull;
  for (unsigned char c : bytes) {
    h ^= c;
    h *= 0x100000001b3ull;
  }
  return h;
}

std::string parameter_hash(const json& resolved_params) {
  char hex[17];
  std::snprintf(hex, sizeof hex, "%016llx",
                static_cast<unsigned long long>(fnv1a64(resolved_params.dump())));
  return hex;
}

json sample_time_to_json(const SampleTime& st, double tick_seconds) {
  json j = {{"kind", to_string(st.kind)}};
  if (st.kind == SampleKind::kDiscrete) {
    j["period"] = st.period;
    j["offset"] = st.offset;
    j["period_ticks"] = to_ticks(st.period, tick_seconds);
    j["offset_ticks"] = to_ticks(st.offset, tick_seconds);
  }
  return j;
}

SampleTime sample_time_from_json(const json& j) {
  if (!j.is_object() || !j.contains("kind") || !j["kind"].is_string()) {
    throw ProtocolError("malformed handshake: sample time without a kind");
  }
  const std::string kind = j["kind"].get<std::string>();
  for (SampleKind k : {SampleKind::kContinuous, SampleKind::kDiscrete, SampleKind::kInherited,
                       SampleKind::kConstant}) {
    if (kind != to_string(k)) continue;
    if (k != SampleKind::kDiscrete) return SampleTime{k, 0.0, 0.0};
    if (!j.contains("period") || !j["period"].is_number() || !j.contains("offset") ||
        !j["offset"].is_number()) {
      throw ProtocolError("malformed handshake: discrete sample time without period/offset");
    }
    return SampleTime::discrete(j["period"].get<double>(), j["offset"].get<double>());
  }
  throw ProtocolError("malformed handshake: unknown sample time kind '" + kind + "'");
}

bool same_sample_time(const SampleTime& a, const SampleTime& b) {
  if (a.kind != b.kind) return false;
  return a.kind != SampleKind::kDiscrete || (a.period == b.period && a.offset == b.offset);
}

}  // namespace aeroblocks::cosim
