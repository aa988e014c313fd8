// Harness (c): the co-simulation wire protocol. The input is the byte stream a client sends.
// First it is cut into frames as cosim::Channel reads them (header check, payload bound) and
// each frame is decoded as either side decodes it (handshake, sample times, parameter hash,
// ERROR text); a header must encode back to the same 40 bytes. Then the same bytes go to an
// `aeroblocks serve` server running in this process on loopback, which must answer and close
// the connection (handshake, block built from the HELLO, STEP frames) without crashing, hanging
// or a sanitizer report; its refusals are the expected outcome for most inputs.
#include <csignal>
#include <cstddef>
#include <cstdio>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <string>
#include <thread>

#include <asio.hpp>
#include <nlohmann/json.hpp>

#include "cosim/protocol.h"
#include "cosim/server.h"
#include "fuzz/harness_support.h"

namespace {

using namespace aeroblocks::cosim;
using json = nlohmann::json;

// Every frame of the stream through the decoders (the parts of the protocol with no socket).
void decode_stream(const std::uint8_t* data, std::size_t size) {
  std::size_t at = 0;
  while (size - at >= kHeaderSize) {
    const std::uint8_t* frame = data + at;
    const FrameHeader h = decode_header(frame);
    std::uint8_t again[kHeaderSize];
    encode_header(h, again);
    if (std::memcmp(again, frame, kHeaderSize) != 0) {
      aeroblocks::fuzz::reject("cosim_fuzzer", "a decoded header must encode to the same bytes", "header differs");
    }
    if (!header_problem(h).empty()) return;  // the channel refuses the rest of the stream
    const std::size_t payload = h.payload_size();
    if (payload > kMaxFrameLength || payload > size - at - kHeaderSize) return;
    const std::uint8_t* body = frame + kHeaderSize;
    switch (h.message_type()) {
      case MessageType::kHello:
      case MessageType::kHelloAck:
        if (payload > kMaxHandshakePayload) return;
        try {
          const Handshake hs = decode_handshake(body, payload);
          if (hs.version == kProtocolVersion && !hs.body.is_object()) {
            aeroblocks::fuzz::reject("cosim_fuzzer", "a decoded handshake body must be an object", hs.body.dump().c_str());
          }
          for (const char* key : {"sample_time", "declared_sample_time", "sample_time_given"}) {
            if (!hs.body.is_object() || !hs.body.contains(key)) continue;
            try {
              sample_time_from_json(hs.body.at(key));
            } catch (const ProtocolError&) {
            }
          }
          if (hs.body.is_object() && hs.body.contains("params")) parameter_hash(hs.body.at("params"));
        } catch (const ProtocolError&) {
        }
        break;
      case MessageType::kError: {
        const ErrorReport r = decode_error(body, payload);
        const auto kind = static_cast<std::uint16_t>(r.kind);
        if (kind < 1 || kind > 3) aeroblocks::fuzz::reject("cosim_fuzzer", "an ERROR kind must be known", r.text.c_str());
        break;
      }
      default:
        break;
    }
    at += kHeaderSize + payload;
  }
}

// One server for the whole run, stopped and joined at exit (before the block registry and the
// other statics it uses are destroyed).
struct InProcessServer {
  std::unique_ptr<Server> server;
  std::thread thread;
  int port = 0;
};

InProcessServer& in_process_server() {
  static InProcessServer* s = [] {
    std::signal(SIGPIPE, SIG_IGN);  // a server that closes first must not kill the harness
    auto* made = new InProcessServer;
    ServerOptions options;
    options.handshake_timeout_s = 5.0;
    options.log = [](const std::string& line) {
      if (aeroblocks::fuzz::verbose()) std::fprintf(stderr, "server: %s\n", line.c_str());
    };
    made->server = std::make_unique<Server>(options);
    made->port = made->server->port();
    made->thread = std::thread([made] { made->server->run(); });
    std::atexit([] {
      InProcessServer& me = in_process_server();
      me.server->stop();
      me.thread.join();
    });
    return made;
  }();
  return *s;
}

// Sends the stream as a client, says it is done (shutdown of its sending side), and reads what
// the server answers until the server closes: a server that neither answers nor closes hangs
// here, which libFuzzer reports as a timeout. libFuzzer's timeout alarm (SIGALRM) interrupts
// blocking calls, so each is retried on EINTR.
void send_to_server(const std::uint8_t* data, std::size_t size) {
  const int port = in_process_server().port;
  asio::io_context io;
  asio::ip::tcp::socket socket(io);
  const asio::ip::tcp::endpoint server(asio::ip::address_v4::loopback(), static_cast<unsigned short>(port));
  std::error_code ec;
  do {
    ec.clear();
    if (socket.is_open()) socket.close(ec);
    socket.connect(server, ec);
  } while (ec == asio::error::interrupted);
  if (ec) aeroblocks::fuzz::reject("cosim_fuzzer", "the server must accept a connection", ec.message().c_str());
  // A server that refused early may have closed: the rest of the stream is then not sent.
  for (std::size_t sent = 0; sent < size;) {
    const std::size_t n = socket.write_some(asio::buffer(data + sent, size - sent), ec);
    if (ec && ec != asio::error::interrupted) break;
    sent += n;
  }
  socket.shutdown(asio::ip::tcp::socket::shutdown_send, ec);
  std::uint8_t sink[4096];
  for (;;) {
    socket.read_some(asio::buffer(sink), ec);
    if (ec && ec != asio::error::interrupted) break;
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  decode_stream(data, size);
  send_to_server(data, size);
  return 0;
}
