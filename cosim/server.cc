#include "cosim/server.h"

#include <algorithm>
#include <atomic>
#include <cctype>
#include <cstdlib>
#include <iostream>
#include <list>
#include <mutex>
#include <numeric>
#include <optional>
#include <thread>

#include "runtime/core/build_paths.h"
#include "runtime/sim/standalone_block.h"
#include "cosim/channel_impl.h"
#include "cosim/protocol.h"
#include "cosim/remote_superblock.h"
#include "runtime/core/errors.h"
#include "runtime/core/limits.h"
#include "runtime/core/params.h"
#include "runtime/core/registry.h"

namespace aeroblocks::cosim {

using json = nlohmann::json;

namespace {

// A failure the session reports to its client in an ERROR frame of this kind.
struct SessionFailure : std::runtime_error {
  SessionFailure(ErrorKind kind, const std::string& message) : std::runtime_error(message), kind(kind) {}
  ErrorKind kind;
};

// The client ended the session with an ERROR frame: nothing to send back.
struct PeerFailure : std::runtime_error {
  using std::runtime_error::runtime_error;
};

[[noreturn]] void protocol_failure(const std::string& message) {
  throw SessionFailure(ErrorKind::kProtocol, message);
}

const json& field(const json& body, const char* name) {
  if (!body.contains(name)) protocol_failure(std::string("malformed handshake: missing '") + name + "'");
  return body.at(name);
}

// Port widths: each from 1 to limits::kMaxPortWidth, at most limits::kMaxPortsPerBlock of them,
// checked before the block sizes anything from them (a HELLO with [50000000] cost 1 GB).
std::vector<int> width_list(const json& body, const char* name) {
  const json& v = field(body, name);
  if (!v.is_array()) protocol_failure(std::string("malformed handshake: '") + name + "' is not a list");
  if (v.size() > static_cast<std::size_t>(limits::kMaxPortsPerBlock))
    throw SessionFailure(ErrorKind::kInput, std::string("'") + name + "' lists " + std::to_string(v.size()) +
                                                " ports, more than this server's limit of " +
                                                std::to_string(limits::kMaxPortsPerBlock));
  std::vector<int> out;
  for (const auto& e : v) {
    if (!e.is_number_integer()) protocol_failure(std::string("malformed handshake: '") + name + "' holds a non-integer");
    const auto w = e.get<long long>();
    if (w < 1 || w > limits::kMaxPortWidth)
      throw SessionFailure(ErrorKind::kInput, std::string("'") + name + "' holds width " + std::to_string(w) +
                                                  ", outside this server's limit of 1 to " + std::to_string(limits::kMaxPortWidth));
    out.push_back(static_cast<int>(w));
  }
  return out;
}

std::string widths_text(const std::vector<int>& w) { return json(w).dump(); }

// A client names reference data by the bare name of a file in this server's data directories
// ("bact" or "bact.json"), never by a path: anything else, and a name that is not there, get one
// answer that tells nothing about the server's file system.
void check_reference(const json& params, const std::vector<std::filesystem::path>& dirs, const ErrorLocation& where) {
  if (!params.is_object() || !params.contains(kReferenceParam)) return;
  const json& ref = params.at(kReferenceParam);
  const std::string name = ref.is_string() ? ref.get<std::string>() : ref.dump();
  bool ok = ref.is_string() && !name.empty() && name.size() <= limits::kMaxNameLength && name.front() != '.' &&
            std::all_of(name.begin(), name.end(), [](char c) { return std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-' || c == '.'; });
  if (ok) {
    ok = false;
    for (const auto& dir : dirs) {
      std::error_code ec;
      ok = ok || std::filesystem::is_regular_file(dir / name, ec) ||
           (std::filesystem::path(name).extension().empty() && std::filesystem::is_regular_file(dir / (name + ".json"), ec));
    }
  }
  if (!ok) {
    throw InputError(where, "reference data '" + name + "' is not available on this server: name a data file of its "
                                                          "data directory (such as \"bact\"), not a path");
  }
}

std::vector<std::filesystem::path> default_data_dirs() {
  std::vector<std::filesystem::path> dirs;
  if (const char* env = std::getenv("AEROBLOCKS_DATA_DIR"); env && *env) dirs.emplace_back(env);
  dirs.emplace_back(builtin_data_dir());
  return dirs;
}

// One client's block, built and checked from its HELLO, then stepped on request.
class Session {
 public:
  Session(Channel& channel, const ServerOptions& options, int number,
          const std::function<void(const std::string&)>& log)
      : channel_(channel), options_(options), number_(number), log_(log) {}

  // Returns normally after a clean shutdown; throws (with the message to log) otherwise.
  void serve() {
    try {
      handshake();
      loop();
    } catch (const SessionFailure& e) {
      fail(e.kind, e.what());
    } catch (const ProtocolError& e) {
      fail(ErrorKind::kProtocol, e.what());
    } catch (const PeerFailure& e) {
      finish_block();
      throw std::runtime_error(std::string(e.what()) + progress());
    } catch (const TransportError& e) {
      // A stalled client still reads: tell it. A closed connection cannot carry a report.
      if (e.reason() == TransportError::Reason::kTimeout) fail(ErrorKind::kProtocol, std::string("server: ") + e.what());
      finish_block();
      throw std::runtime_error(std::string(e.what()) + progress());
    }
    finish_block();
  }

  std::string description() const {
    return block_ ? "block '" + id_ + "' (" + type_ + ")" : std::string("no block yet");
  }
  std::uint64_t requests() const { return expected_seq_ - 1; }

 private:
  std::string progress() const {
    if (!block_) return " (during the handshake)";
    return " (after " + std::to_string(requests()) + " requests, at discrete step " + std::to_string(step_) + ")";
  }

  [[noreturn]] void fail(ErrorKind kind, const std::string& message) {
    // Tell the client why, briefly (it may be gone already), then end the session.
    try {
      const auto frame = encode_error(kind, message);
      channel_.write_all(frame.data(), frame.size(), 1.0, "the ERROR frame");
      channel_.close_after_error(0.25);
    } catch (const std::exception&) {
    }
    finish_block();
    throw std::runtime_error(message + progress());
  }

  void finish_block() {
    if (block_ && initialized_) {
      initialized_ = false;
      try {
        block_->finish();
      } catch (const std::exception& e) {
        log_("session " + std::to_string(number_) + ": finish() of " + description() + " failed: " + e.what());
      }
    }
  }

  void handshake() {
    std::vector<std::uint8_t> frame;
    const FrameHeader h = channel_.read_frame(frame, options_.handshake_timeout_s, "the HELLO handshake");
    if (h.message_type() != MessageType::kHello) {
      protocol_failure(std::string("expected a HELLO handshake first, got ") + to_string(h.message_type()));
    }
    const Handshake hs = decode_handshake(frame.data() + kHeaderSize, h.payload_size());
    if (hs.version != kProtocolVersion) {
      protocol_failure("protocol version mismatch: the client speaks version " + std::to_string(hs.version) +
                       ", this server speaks version " + std::to_string(kProtocolVersion));
    }
    const json& body = hs.body;
    try {
      id_ = field(body, "block_id").get<std::string>();
      type_ = field(body, "type").get<std::string>();
      const std::string file = body.value("file", std::string("<remote client>"));
      const json& params = field(body, "params");
      const std::string client_hash = field(body, "param_hash").get<std::string>();
      tick_seconds_ = field(body, "tick").get<double>();
      timeout_s_ = field(body, "timeout_s").get<double>();
      if (!(tick_seconds_ > 0.0) || !(timeout_s_ > 0.0)) protocol_failure("malformed handshake: tick and timeout_s must be positive");
      const json& given = field(body, "sample_time_given");
      std::optional<SampleTime> sample_time_given;
      if (!given.is_null()) sample_time_given = sample_time_from_json(given);
      const SampleTime declared = sample_time_from_json(field(body, "declared_sample_time"));
      const SampleTime final_st = sample_time_from_json(field(body, "sample_time"));
      const std::vector<int> input_widths = width_list(body, "input_widths");
      const std::vector<int> output_widths = width_list(body, "output_widths");
      for (const auto* widths : {&input_widths, &output_widths}) {
        const long long total = std::accumulate(widths->begin(), widths->end(), 0LL);
        if (total > limits::kMaxPortWidth)
          throw SessionFailure(ErrorKind::kInput, "the port widths " + widths_text(*widths) + " add up to " + std::to_string(total) +
                                                      ", more than this server's limit of " + std::to_string(limits::kMaxPortWidth));
      }
      const int discrete_states = field(body, "discrete_states").get<int>();
      const int modes = field(body, "modes").get<int>();

      // Build the block exactly as the client's compiler built its declaration.
      ParamEnvironment env;
      env.data_dirs = options_.data_dirs.empty() ? default_data_dirs() : options_.data_dirs;
      env.data_dirs_only = true;
      env.file = file;
      check_reference(params, env.data_dirs, ErrorLocation{file, id_, kReferenceParam});
      const auto* entry = BlockRegistry::global().find(type_);
      if (!entry) instantiate_block(type_, params, env, id_);  // throws the unknown-type InputError
      std::optional<Params> resolved;
      try {
        resolved.emplace(entry->schema.params, params, env, id_);
      } catch (const InputError& e) {
        // The server's own data file failed to parse: say so without its path or contents.
        if (e.where().field != kReferenceParam) throw;
        throw InputError(ErrorLocation{file, id_, kReferenceParam},
                         "reference data '" + params.at(kReferenceParam).get<std::string>() + "' on this server cannot be read");
      }
      const Params& validated = *resolved;
      // Both sides resolved the same parameters to the same values, or the results would differ.
      const std::string server_hash = parameter_hash(validated.resolved());
      if (server_hash != client_hash) {
        protocol_failure("parameter hash mismatch for block '" + id_ + "' (" + type_ + "): the client's resolved parameters hash to " +
                         client_hash + ", this server's resolution of them to " + server_hash +
                         " (different aeroblocks versions or reference data on the two sides?)");
      }
      block_ = entry->factory(BlockConfig{validated, id_, sample_time_given});
      if (!same_sample_time(block_->sample_time(), declared)) {
        protocol_failure("sample time mismatch for block '" + id_ + "': this server's " + type_ + " declares " +
                         block_->sample_time().describe() + ", the client's declares " + declared.describe());
      }
      try {
        resolve_input_widths(*block_, input_widths);
      } catch (const std::invalid_argument& e) {
        protocol_failure("input widths " + widths_text(input_widths) + " do not fit block '" + id_ + "': " + e.what());
      }
      std::vector<int> server_output_widths;
      for (const auto& o : block_->outputs_decl()) server_output_widths.push_back(o.width);
      if (server_output_widths != output_widths) {
        protocol_failure("output widths mismatch for block '" + id_ + "': the client expects " + widths_text(output_widths) +
                         ", this server's block has " + widths_text(server_output_widths));
      }
      if (block_->num_discrete_states() != discrete_states || block_->num_modes() != modes) {
        protocol_failure("state size mismatch for block '" + id_ + "': the client's declaration has " +
                         std::to_string(discrete_states) + " discrete states and " + std::to_string(modes) +
                         " modes, this server's block " + std::to_string(block_->num_discrete_states()) + " and " +
                         std::to_string(block_->num_modes()));
      }
      if (!same_sample_time(block_->sample_time(), final_st)) block_->override_sample_time(final_st);
      std::string why;
      if (!block_->can_run_remotely(&why)) {
        throw InputError(ErrorLocation{file, id_, "remote"}, "block type '" + type_ + "' cannot run remotely: " + why);
      }
      executor_ = std::make_unique<StandaloneBlock>(*block_);
      block_->initialize();
      initialized_ = true;
      nu_ = static_cast<std::size_t>(executor_->total_input_width());
      ny_ = static_cast<std::size_t>(executor_->total_output_width());
      discrete_ = final_st.kind == SampleKind::kDiscrete;

      json ack = {{"block_id", id_},
                  {"type", type_},
                  {"param_hash", server_hash},
                  {"input_widths", input_widths},
                  {"output_widths", server_output_widths},
                  {"sample_time", sample_time_to_json(block_->sample_time(), tick_seconds_)},
                  {"discrete_states", block_->num_discrete_states()},
                  {"modes", block_->num_modes()},
                  {"server", "aeroblocks serve"}};
      if (const auto* body = dynamic_cast<const RemoteSuperblockBody*>(block_.get())) ack["body_hash"] = body->body_hash();
      const auto reply = encode_handshake(MessageType::kHelloAck, kProtocolVersion, ack);
      channel_.write_all(reply.data(), reply.size(), timeout_s_, "the HELLO_ACK handshake");
    } catch (const InputError& e) {
      throw SessionFailure(ErrorKind::kInput, e.what());
    } catch (const json::exception& e) {
      protocol_failure(std::string("malformed handshake: ") + e.what());
    } catch (const SessionFailure&) {
      throw;
    } catch (const ProtocolError&) {
      throw;
    } catch (const TransportError&) {
      throw;
    } catch (const std::exception& e) {
      throw SessionFailure(ErrorKind::kRun, "building or initializing block '" + id_ + "' (" + type_ + ") failed: " + e.what());
    }
    log_("session " + std::to_string(number_) + " with " + channel_.peer() + ": hosting " + description());
  }

  void loop() {
    // The largest request: a pending update (time, tick, inputs) and inputs to evaluate at.
    std::vector<std::uint8_t> request(kHeaderSize + 16 + 16 * nu_);
    std::vector<std::uint8_t> reply(kHeaderSize + 8 * ny_);
    for (;;) {
      const FrameHeader h = channel_.read_header(request.data(), timeout_s_, "the next request");
      if (h.message_type() == MessageType::kShutdown) {
        FrameHeader bye;
        bye.type = static_cast<std::uint16_t>(MessageType::kBye);
        bye.seq = h.seq;
        bye.step = step_;
        const auto frame = encode_frame(bye, nullptr, 0);
        channel_.write_all(frame.data(), frame.size(), timeout_s_, "BYE");
        return;
      }
      if (h.message_type() == MessageType::kError) {
        if (h.payload_size() > kMaxHandshakePayload)
          protocol_failure("malformed ERROR: " + std::to_string(h.payload_size()) + " bytes of text, more than the limit of " +
                           std::to_string(kMaxHandshakePayload));
        std::vector<std::uint8_t> text(h.payload_size());
        channel_.read_exact(text.data(), text.size(), timeout_s_, "the ERROR text");
        const ErrorReport report = decode_error(text.data(), text.size());
        throw PeerFailure("the client reported: " + report.text);
      }
      if (h.message_type() != MessageType::kStep) {
        protocol_failure(std::string("malformed frame: expected STEP or SHUTDOWN, got ") + to_string(h.message_type()));
      }
      if (h.seq != expected_seq_) {
        protocol_failure("out-of-sequence frame: expected request " + std::to_string(expected_seq_) + ", got request " +
                         std::to_string(h.seq));
      }
      const bool has_update = h.flags & kFlagHasUpdate;
      const bool evaluate = h.flags & kFlagEvaluate;
      const std::size_t expected = (has_update ? 16 + 8 * nu_ : 0) + (evaluate ? 8 * nu_ : 0);
      if ((h.flags & ~(kFlagIntegrating | kFlagHasUpdate | kFlagEvaluate)) || (!has_update && !evaluate)) {
        protocol_failure("malformed STEP: flags " + std::to_string(h.flags));
      }
      if (h.payload_size() != expected) {
        protocol_failure("malformed STEP: payload of " + std::to_string(h.payload_size()) + " bytes, expected " +
                         std::to_string(expected) + " for " + std::to_string(nu_) + " inputs");
      }
      const std::uint64_t step_after = step_ + (has_update ? 1 : 0);
      if (h.step != step_after) {
        protocol_failure("out-of-sequence frame: request " + std::to_string(h.seq) + " is for discrete step " +
                         std::to_string(h.step) + ", this server is at step " + std::to_string(step_after));
      }
      channel_.read_exact(request.data() + kHeaderSize, expected, timeout_s_, "the STEP payload");
      const std::uint8_t* p = request.data() + kHeaderSize;
      try {
        if (has_update) {
          const double t_update = get_f64(p);
          const std::int64_t tick_update = get_i64(p + 8);
          if (step_ > 0 && tick_update <= last_update_tick_) {
            protocol_failure("out-of-sequence frame: update at tick " + std::to_string(tick_update) +
                             " does not follow the previous update at tick " + std::to_string(last_update_tick_));
          }
          get_f64_array(p + 16, executor_->packed_inputs().data(), nu_);
          executor_->discrete_update(t_update);
          last_update_tick_ = tick_update;
          step_ = step_after;
          p += 16 + 8 * nu_;
        }
        if (evaluate) {
          if (discrete_ && step_ > 0 && h.tick < last_update_tick_) {
            protocol_failure("out-of-sequence frame: evaluation at tick " + std::to_string(h.tick) +
                             " precedes the last update at tick " + std::to_string(last_update_tick_));
          }
          get_f64_array(p, executor_->packed_inputs().data(), nu_);
          executor_->evaluate_outputs(h.time, h.flags & kFlagIntegrating);
        }
      } catch (const InputError& e) {
        throw SessionFailure(ErrorKind::kInput, e.what());
      } catch (const SessionFailure&) {
        throw;
      } catch (const std::exception& e) {
        throw SessionFailure(ErrorKind::kRun, "block '" + id_ + "' (" + type_ + ") failed at t = " +
                                                  std::to_string(h.time) + " s: " + e.what());
      }
      FrameHeader out;
      out.type = static_cast<std::uint16_t>(evaluate ? MessageType::kOutputs : MessageType::kUpdated);
      out.seq = h.seq;
      out.step = step_;
      out.tick = h.tick;
      out.time = h.time;
      const std::size_t payload = evaluate ? 8 * ny_ : 0;
      out.length = static_cast<std::uint32_t>(kHeaderSize - kLengthFieldSize + payload);
      encode_header(out, reply.data());
      if (evaluate) put_f64_array(reply.data() + kHeaderSize, executor_->packed_outputs().data(), ny_);
      channel_.write_all(reply.data(), kHeaderSize + payload, timeout_s_, "the reply");
      ++expected_seq_;
    }
  }

  Channel& channel_;
  const ServerOptions& options_;
  int number_;
  const std::function<void(const std::string&)>& log_;

  std::string id_, type_;
  double tick_seconds_ = kDefaultTickSeconds;
  double timeout_s_ = 10.0;
  std::unique_ptr<Block> block_;
  std::unique_ptr<StandaloneBlock> executor_;
  bool initialized_ = false;
  bool discrete_ = false;
  std::size_t nu_ = 0, ny_ = 0;
  std::uint64_t expected_seq_ = 1;
  std::uint64_t step_ = 0;
  std::int64_t last_update_tick_ = 0;
};

}  // namespace

struct SessionThread {
  std::shared_ptr<Channel> channel;
  std::thread thread;
  std::shared_ptr<std::atomic<bool>> done;
};

struct Server::State {
  ServerOptions options;
  std::function<void(const std::string&)> log;
  asio::io_context io;
  asio::ip::tcp::acceptor acceptor{io};
  std::optional<asio::signal_set> signals;
  std::unique_ptr<Channel::Impl> pending;  // the connection being accepted
  std::mutex mutex;
  std::list<SessionThread> sessions;
  ServeSummary summary;
  std::atomic<bool> stopping{false};
  int next_session = 1;
  int port = 0;
  std::string address;

  void start_accept() {
    pending = std::make_unique<Channel::Impl>();
    acceptor.async_accept(pending->socket, [this](const std::error_code& ec) { on_accept(ec); });
  }

  void on_accept(const std::error_code& ec) {
    if (ec) {
      if (ec != asio::error::operation_aborted && !stopping) {
        log("accept failed on " + address + ": " + ec.message());
        start_accept();
      }
      return;
    }
    auto impl = std::move(pending);
    std::error_code ignored;
    const auto remote = impl->socket.remote_endpoint(ignored);
    impl->peer = ignored ? std::string("an unknown peer") : endpoint_text(remote);
    impl->socket.set_option(asio::ip::tcp::no_delay(true), ignored);
    auto channel = std::make_shared<Channel>(std::move(impl));
    const int number = next_session++;
    auto done = std::make_shared<std::atomic<bool>>(false);
    {
      std::lock_guard lock(mutex);
      reap_finished();
      // Each session holds a thread and its block: past the cap, a client is told at once
      // and disconnected, so a flood of connections cannot exhaust the server.
      if (sessions.size() >= static_cast<std::size_t>(limits::kMaxServerConnections)) {
        log("session " + std::to_string(number) + ": refused " + channel->peer() + ": " + std::to_string(sessions.size()) +
            " sessions in progress (the limit)");
        try {
          const auto frame = encode_error(ErrorKind::kRun, "server busy: " + std::to_string(sessions.size()) +
                                                               " sessions in progress, the limit of this server; try again later");
          channel->write_all(frame.data(), frame.size(), 0.1, "the ERROR frame");
          channel->close_after_error(0.0);
        } catch (const std::exception&) {
        }
        channel->close();
        start_accept();
        return;
      }
      sessions.push_back({channel, std::thread([this, channel, number, done] {
                            run_session(*channel, number);
                            *done = true;
                            if (options.once) stop_from_session();
                          }),
                          done});
    }
    if (options.once) {
      acceptor.close(ignored);  // one client only: refuse the next connections
    } else {
      start_accept();
    }
  }

  void run_session(Channel& channel, int number) {
    log("session " + std::to_string(number) + ": client " + channel.peer() + " connected");
    Session session(channel, options, number, log);
    try {
      session.serve();
      std::lock_guard lock(mutex);
      ++summary.sessions_ok;
      log("session " + std::to_string(number) + " with " + channel.peer() + " ended cleanly after " +
          std::to_string(session.requests()) + " requests (" + session.description() + ")");
    } catch (const std::exception& e) {
      std::lock_guard lock(mutex);
      ++summary.sessions_failed;
      summary.last_error = e.what();
      log("session " + std::to_string(number) + " with " + channel.peer() + " failed: " + e.what());
    }
    channel.close();
  }

  void reap_finished() {  // with mutex held
    for (auto it = sessions.begin(); it != sessions.end();) {
      if (*it->done) {
        it->thread.join();
        it = sessions.erase(it);
      } else {
        ++it;
      }
    }
  }

  void stop_from_session() {
    asio::post(io, [this] { close_listeners(); });
  }

  void close_listeners() {
    stopping = true;
    std::error_code ignored;
    acceptor.close(ignored);
    if (signals) signals->cancel(ignored);
  }
};

Server::Server(ServerOptions options) : state_(std::make_unique<State>()) {
  auto& s = *state_;
  s.options = std::move(options);
  s.log = s.options.log ? s.options.log : [](const std::string& line) { std::cerr << "aeroblocks serve: " << line << std::endl; };
  if (s.options.port < 0 || s.options.port > 65535) {
    throw InputError(ErrorLocation{"", "", "--port"}, "expected a port number in [0, 65535], got " + std::to_string(s.options.port));
  }
  std::error_code ec;
  const std::string bind = s.options.bind_address == "localhost" ? "127.0.0.1" : s.options.bind_address;
  const auto address = asio::ip::make_address(bind, ec);
  if (ec) {
    throw InputError(ErrorLocation{"", "", "--bind"},
                     "'" + s.options.bind_address + "' is not an IP address (e.g. 127.0.0.1, or 0.0.0.0 for every interface)");
  }
  const asio::ip::tcp::endpoint endpoint(address, static_cast<unsigned short>(s.options.port));
  const std::string where = endpoint_text(endpoint);
  s.acceptor.open(endpoint.protocol(), ec);
  if (!ec) s.acceptor.set_option(asio::socket_base::reuse_address(true), ec);
  if (!ec) s.acceptor.bind(endpoint, ec);
  if (ec == asio::error::address_in_use) {
    throw RunError("cannot listen on " + where + ": the port is already in use (another `aeroblocks serve` or another "
                   "program holds it); choose another --port");
  }
  if (!ec) s.acceptor.listen(asio::socket_base::max_listen_connections, ec);
  if (ec) throw RunError("cannot listen on " + where + ": " + ec.message());
  s.port = s.acceptor.local_endpoint().port();
  s.address = endpoint_text(asio::ip::tcp::endpoint(address, static_cast<unsigned short>(s.port)));
}

Server::~Server() {
  stop();
  std::lock_guard lock(state_->mutex);
  for (auto& session : state_->sessions) {
    if (session.thread.joinable()) session.thread.join();
  }
}

int Server::port() const { return state_->port; }
std::string Server::address() const { return state_->address; }

ServeSummary Server::run() {
  auto& s = *state_;
  if (s.options.stop_on_signals) {
    s.signals.emplace(s.io, SIGINT, SIGTERM);
    s.signals->async_wait([this](const std::error_code& ec, int) {
      if (!ec) {
        state_->log("stopping (signal)");
        stop();
      }
    });
  }
  if (!s.stopping) s.start_accept();
  s.io.run();
  std::list<SessionThread> sessions;
  {
    std::lock_guard lock(s.mutex);
    sessions.swap(s.sessions);
  }
  for (auto& session : sessions) session.thread.join();
  std::lock_guard lock(s.mutex);
  return s.summary;
}

void Server::stop() {
  auto& s = *state_;
  s.stopping = true;
  asio::post(s.io, [&s] { s.close_listeners(); });
  std::lock_guard lock(s.mutex);
  for (auto& session : s.sessions) session.channel->interrupt();
}

}  // namespace aeroblocks::cosim
