// The wire format against hand-computed bytes and published hash values.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "cosim/protocol.h"
#include "tests/cosim/cosim_test_support.h"

namespace aeroblocks::cosim {
namespace {

using json = nlohmann::json;

TEST(CosimProtocol, DoublesAreLittleEndianIeee754) {
  std::uint8_t b[8];
  put_f64(b, 1.0);  // 0x3FF0000000000000
  const std::uint8_t one[8] = {0, 0, 0, 0, 0, 0, 0xF0, 0x3F};
  EXPECT_EQ(0, std::memcmp(b, one, 8));
  put_f64(b, -2.5);  // sign 1, exponent 0x400, mantissa 0x4000000000000 -> 0xC004000000000000
  const std::uint8_t minus_two_and_half[8] = {0, 0, 0, 0, 0, 0, 0x04, 0xC0};
  EXPECT_EQ(0, std::memcmp(b, minus_two_and_half, 8));
  // The array fast path writes the same bytes as the element-wise one.
  const double values[3] = {1.0, -2.5, std::numeric_limits<double>::denorm_min()};
  std::uint8_t arr[24], one_by_one[24];
  put_f64_array(arr, values, 3);
  for (int i = 0; i < 3; ++i) put_f64(one_by_one + 8 * i, values[i]);
  EXPECT_EQ(0, std::memcmp(arr, one_by_one, 24));
  EXPECT_EQ(arr[16], 1);  // denorm_min is the bit pattern 0x...01
}

TEST(CosimProtocol, HeaderLayoutIsFixed) {
  FrameHeader h;
  h.length = 36 + 8;
  h.type = static_cast<std::uint16_t>(MessageType::kStep);
  h.flags = kFlagEvaluate | kFlagIntegrating;
  h.seq = 0x0102030405060708ull;
  h.step = 7;
  h.tick = -3;
  h.time = 1.0;
  std::uint8_t b[kHeaderSize];
  encode_header(h, b);
  EXPECT_EQ(b[0], 44);  // length, little-endian u32
  EXPECT_EQ(b[1], 0);
  EXPECT_EQ(b[4], 3);   // STEP
  EXPECT_EQ(b[6], 5);   // flags
  EXPECT_EQ(b[8], 0x08);  // seq's lowest byte first
  EXPECT_EQ(b[15], 0x01);
  EXPECT_EQ(b[16], 7);
  EXPECT_EQ(b[24], 0xFD);  // -3 in two's complement
  EXPECT_EQ(b[31], 0xFF);
  EXPECT_EQ(b[38], 0xF0);
  EXPECT_EQ(b[39], 0x3F);
  const FrameHeader back = decode_header(b);
  EXPECT_EQ(back.length, h.length);
  EXPECT_EQ(back.seq, h.seq);
  EXPECT_EQ(back.tick, -3);
  EXPECT_EQ(back.time, 1.0);
  EXPECT_EQ(back.payload_size(), 8u);
}

TEST(CosimProtocol, MalformedHeadersAreNamed) {
  FrameHeader h;
  h.type = static_cast<std::uint16_t>(MessageType::kStep);
  h.length = 10;
  EXPECT_NE(header_problem(h).find("shorter than the 36-byte header"), std::string::npos);
  h.length = kMaxFrameLength + 1;
  EXPECT_NE(header_problem(h).find("exceeds the limit"), std::string::npos);
  h.length = 36;
  h.type = 99;
  EXPECT_NE(header_problem(h).find("unknown message type 99"), std::string::npos);
  h.type = static_cast<std::uint16_t>(MessageType::kBye);
  EXPECT_EQ(header_problem(h), "");
}

TEST(CosimProtocol, HandshakeCarriesMagicVersionAndJson) {
  const auto frame = encode_handshake(MessageType::kHello, 1, json{{"type", "math.gain"}});
  ASSERT_GE(frame.size(), kHeaderSize + 12);
  EXPECT_EQ(0, std::memcmp(frame.data() + kHeaderSize, "aeroblks", 8));
  EXPECT_EQ(get_u32(frame.data() + kHeaderSize + 8), 1u);
  const FrameHeader h = decode_header(frame.data());
  EXPECT_EQ(h.payload_size(), frame.size() - kHeaderSize);
  const Handshake hs = decode_handshake(frame.data() + kHeaderSize, h.payload_size());
  EXPECT_EQ(hs.body["type"], "math.gain");
  // Another version's body is not interpreted (its layout may differ).
  const auto v2 = encode_handshake(MessageType::kHello, 2, json{{"x", 1}});
  EXPECT_EQ(decode_handshake(v2.data() + kHeaderSize, v2.size() - kHeaderSize).version, 2u);
  const std::string http = "GET / HTTP/1.1\r\n\r\n";
  EXPECT_THROW(decode_handshake(reinterpret_cast<const std::uint8_t*>(http.data()), http.size()), ProtocolError);
}

// A HELLO nested 20,000 levels deep (40 KB, inside the payload cap) is refused by the depth
// bound before the recursive parser sees it: a message, not a stack overflow.
TEST(CosimProtocol, DeeplyNestedHandshakeIsRefusedByTheDepthBound) {
  std::string payload = "aeroblks";
  payload.append({1, 0, 0, 0});  // version 1, little-endian
  payload += std::string(20000, '[') + std::string(20000, ']');
  try {
    decode_handshake(reinterpret_cast<const std::uint8_t*>(payload.data()), payload.size());
    FAIL() << "accepted";
  } catch (const ProtocolError& e) {
    EXPECT_NE(std::string(e.what()).find("malformed handshake JSON"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("nest"), std::string::npos) << e.what();
  }
}

TEST(CosimProtocol, ErrorFrameRoundTrip) {
  const auto frame = encode_error(ErrorKind::kInput, "bad k");
  const FrameHeader h = decode_header(frame.data());
  EXPECT_EQ(h.message_type(), MessageType::kError);
  const ErrorReport r = decode_error(frame.data() + kHeaderSize, h.payload_size());
  EXPECT_EQ(r.kind, ErrorKind::kInput);
  EXPECT_EQ(r.text, "bad k");
}

TEST(CosimProtocol, Fnv1a64MatchesPublishedVectors) {
  // Test vectors of the FNV reference (Fowler/Noll/Vo), 64-bit FNV-1a.
  EXPECT_EQ(fnv1a64(""), 0xcbf29ce484222325ull);
  EXPECT_EQ(fnv1a64("a"), 0xaf63dc4c8601ec8cull);
  EXPECT_EQ(fnv1a64("foobar"), 0x85944171f73967e8ull);
}

TEST(CosimProtocol, ParameterHashIsCanonicalAndStableUnderReResolution) {
  // Key order in the source text does not matter; values do, to the last bit.
  EXPECT_EQ(parameter_hash(json::parse(R"({"a":1,"b":[0.1,2]})")),
            parameter_hash(json::parse(R"({"b":[0.1,2],"a":1})")));
  EXPECT_NE(parameter_hash(json{{"k", 0.1}}), parameter_hash(json{{"k", std::nextafter(0.1, 1.0)}}));
  // The server re-resolves the client's resolved parameters: the result must hash the same,
  // including doubles that need all 17 digits.
  const json first = testing::resolved_params("math.gain", {{"k", json::array({json::array({0.1, 1.0 / 3.0}),
                                                                               json::array({1e-300, -2})})}});
  const json again = testing::resolved_params("math.gain", json::parse(first.dump()));
  EXPECT_EQ(parameter_hash(first), parameter_hash(again));
  EXPECT_EQ(again["k"][0][1].get<double>(), 1.0 / 3.0);
}

TEST(CosimProtocol, SampleTimesTravelInSecondsAndTicks) {
  const json j = sample_time_to_json(SampleTime::discrete(0.005, 0.001), 1e-9);
  EXPECT_EQ(j["period_ticks"], 5000000);
  EXPECT_EQ(j["offset_ticks"], 1000000);
  EXPECT_TRUE(same_sample_time(sample_time_from_json(j), SampleTime::discrete(0.005, 0.001)));
  EXPECT_TRUE(same_sample_time(sample_time_from_json(sample_time_to_json(SampleTime::continuous(), 1e-9)),
                               SampleTime::continuous()));
  EXPECT_THROW(sample_time_from_json(json{{"kind", "sometimes"}}), ProtocolError);
}

}  // namespace
}  // namespace aeroblocks::cosim
