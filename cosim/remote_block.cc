#include "cosim/remote_block.h"

#include <algorithm>
#include <cmath>
#include <cstring>

#include "cosim/channel.h"
#include "cosim/protocol.h"
#include "cosim/remote_superblock.h"
#include "runtime/core/errors.h"

namespace aeroblocks::cosim {

using json = nlohmann::json;

void install_remote_blocks() {
  register_remote_superblock_block();
  set_remote_block_factory([](std::unique_ptr<Block> local, const RemoteBlockRequest& request) {
    return std::unique_ptr<Block>(new RemoteBlock(std::move(local), request));
  });
}

RemoteEndpoint parse_remote_endpoint(const json& remote, const std::string& file, const std::string& id) {
  auto fail = [&](const std::string& field, const std::string& message) {
    throw InputError(ErrorLocation{file, id, field}, message);
  };
  if (!remote.is_object()) {
    fail("remote", "expected an object {\"host\": \"...\", \"port\": P, \"timeout_s\": T}, got " + remote.dump());
  }
  RemoteEndpoint e;
  const std::vector<std::string> known = {"host", "port", "timeout_s"};
  for (auto it = remote.begin(); it != remote.end(); ++it) {
    if (std::find(known.begin(), known.end(), it.key()) == known.end()) {
      fail("remote." + it.key(), "unknown key" + did_you_mean(it.key(), known) + "; \"remote\" takes host, port, timeout_s");
    }
  }
  if (remote.contains("host")) {
    if (!remote["host"].is_string() || remote["host"].get<std::string>().empty()) {
      fail("remote.host", "expected a host name or IP address, got " + remote["host"].dump());
    }
    e.host = remote["host"].get<std::string>();
  }
  if (!remote.contains("port")) fail("remote.port", "missing: the port `aeroblocks serve --port P` listens on");
  const json& port = remote["port"];
  if (!port.is_number_integer() || port.get<long long>() < 1 || port.get<long long>() > 65535) {
    fail("remote.port", "expected a whole number in [1, 65535], got " + port.dump());
  }
  e.port = port.get<int>();
  if (remote.contains("timeout_s")) {
    const json& t = remote["timeout_s"];
    if (!t.is_number() || !(t.get<double>() > 0.0) || !(t.get<double>() <= 86400.0)) {
      fail("remote.timeout_s", "expected a number of seconds in (0, 86400], got " + t.dump());
    }
    e.timeout_s = t.get<double>();
  }
  return e;
}

RemoteBlock::RemoteBlock(std::unique_ptr<Block> local, const RemoteBlockRequest& request)
    : Block(local->type()),
      local_(std::move(local)),
      request_(request),
      declared_sample_time_(local_->sample_time()),
      tick_seconds_(kDefaultTickSeconds) {
  endpoint_ = parse_remote_endpoint(request.remote, request.file, request.id);
  check_remotable(*local_);
  for (const auto& in : local_->inputs()) declare_input(in.name, in.width);
  for (const auto& out : local_->outputs_decl()) declare_output(out.name, out.width, out.feedthrough);
  declare_sample_time(local_->sample_time());
}

RemoteBlock::~RemoteBlock() = default;

void RemoteBlock::check_remotable(const Block& block) const {
  std::string why;
  if (!block.can_run_remotely(&why)) {
    throw InputError(ErrorLocation{request_.file, request_.id, "remote"},
                     "block '" + request_.id + "' (" + block.type() + ") cannot run remotely: " + why);
  }
}

void RemoteBlock::on_input_widths(std::span<const int> widths) {
  // The local declaration sizes its outputs (and states) from the widths; mirror its outputs.
  for (std::size_t i = 0; i < widths.size() && i < local_->inputs().size(); ++i) {
    if (local_->inputs()[i].width == kInheritWidth) local_->resolve_input_width(static_cast<int>(i), widths[i]);
  }
  local_->on_input_widths(widths);
  for (std::size_t i = 0; i < local_->outputs_decl().size(); ++i) {
    set_output_width(static_cast<int>(i), local_->outputs_decl()[i].width);
  }
  // A remote superblock learns its rate from its body, compiled only now.
  if (!same_sample_time(local_->sample_time(), sample_time())) declare_sample_time(local_->sample_time());
  check_remotable(*local_);  // states sized from the widths may appear only now
}

std::string RemoteBlock::where() const {
  return "block '" + request_.id + "' (" + type() + " on " + endpoint_.host + ":" + std::to_string(endpoint_.port) + ")";
}

void RemoteBlock::fail(const std::string& what, bool tell_server) const {
  broken_ = true;
  if (channel_ && channel_->is_open() && tell_server) {
    try {
      const auto frame = encode_error(ErrorKind::kProtocol, "client " + where() + ": " + what);
      channel_->write_all(frame.data(), frame.size(), 0.5, "the ERROR frame");
      channel_->close_after_error(0.0);  // drop unread input without waiting: no reset
    } catch (const std::exception&) {
    }
  }
  if (channel_) channel_->close();
  throw RunError(where() + ": " + what);
}

void RemoteBlock::raise_server_error(const std::uint8_t* payload, std::size_t size) const {
  const ErrorReport report = decode_error(payload, size);
  broken_ = true;
  if (channel_) channel_->close();
  if (report.kind == ErrorKind::kInput) {
    throw InputError(ErrorLocation{request_.file, request_.id, "remote"},
                     "the server " + endpoint_.host + ":" + std::to_string(endpoint_.port) + " rejected the block: " + report.text);
  }
  throw RunError(where() + ": the server reported: " + report.text);
}

void RemoteBlock::initialize() {
  if (channel_) channel_->close();
  channel_.reset();
  seq_ = step_ = 0;
  broken_ = false;
  pending_update_ = false;
  cache_valid_ = false;

  u_widths_.clear();
  y_widths_.clear();
  nu_ = ny_ = 0;
  for (const auto& in : inputs()) {
    if (in.width < 1) fail("input '" + in.name + "' has no resolved width");
    u_widths_.push_back(in.width);
    nu_ += in.width;
  }
  for (const auto& out : outputs_decl()) {
    if (out.width < 0) fail("output '" + out.name + "' has no resolved width");
    y_widths_.push_back(out.width);
    ny_ += out.width;
  }
  request_buffer_.assign(kHeaderSize + 16 + 16 * nu_, 0);
  reply_buffer_.assign(kHeaderSize + 8 * ny_, 0);
  update_inputs_.assign(nu_, 0.0);
  cached_request_.assign(16 + 8 * nu_, 0);
  cached_outputs_.assign(ny_, 0.0);

  try {
    channel_ = Channel::connect(endpoint_.host, endpoint_.port, endpoint_.timeout_s);
  } catch (const TransportError& e) {
    fail(e.what(), false);
  }

  const json sample_given = request_.sample_time ? sample_time_to_json(*request_.sample_time, tick_seconds_) : json();
  const std::string hash = parameter_hash(request_.params);
  const json hello = {{"block_id", request_.id},
                      {"type", type()},
                      {"file", request_.file},
                      {"params", request_.params},
                      {"param_hash", hash},
                      {"tick", tick_seconds_},
                      {"timeout_s", endpoint_.timeout_s},
                      {"sample_time_given", sample_given},
                      {"declared_sample_time", sample_time_to_json(declared_sample_time_, tick_seconds_)},
                      {"sample_time", sample_time_to_json(sample_time(), tick_seconds_)},
                      {"input_widths", u_widths_},
                      {"output_widths", y_widths_},
                      {"discrete_states", local_->num_discrete_states()},
                      {"modes", local_->num_modes()}};
  std::vector<std::uint8_t> frame = encode_handshake(MessageType::kHello, kProtocolVersion, hello);
  try {
    channel_->write_all(frame.data(), frame.size(), endpoint_.timeout_s, "the HELLO handshake");
    const FrameHeader h = channel_->read_frame(frame, endpoint_.timeout_s, "the HELLO_ACK handshake");
    if (h.message_type() == MessageType::kError) raise_server_error(frame.data() + kHeaderSize, h.payload_size());
    if (h.message_type() != MessageType::kHelloAck) {
      fail(std::string("malformed handshake: expected HELLO_ACK, got ") + to_string(h.message_type()));
    }
    const Handshake ack = decode_handshake(frame.data() + kHeaderSize, h.payload_size());
    if (ack.version != kProtocolVersion) {
      fail("protocol version mismatch: the server speaks version " + std::to_string(ack.version) +
           ", this client speaks version " + std::to_string(kProtocolVersion));
    }
    const json& b = ack.body;
    if (b.value("type", std::string()) != type()) {
      fail("handshake mismatch: the server hosts '" + b.value("type", std::string()) + "', not " + type());
    }
    const std::string server_hash = b.value("param_hash", std::string());
    if (server_hash != hash) {
      fail("parameter hash mismatch: this client's resolved parameters hash to " + hash + ", the server's to " +
           server_hash + " (different aeroblocks versions or reference data on the two sides?)");
    }
    if (b.value("input_widths", std::vector<int>()) != u_widths_ ||
        b.value("output_widths", std::vector<int>()) != y_widths_) {
      fail("handshake mismatch: the server's port widths (inputs " + b.value("input_widths", json()).dump() + ", outputs " +
           b.value("output_widths", json()).dump() + ") differ from this client's (inputs " + json(u_widths_).dump() +
           ", outputs " + json(y_widths_).dump() + ")");
    }
    if (!b.contains("sample_time") || !same_sample_time(sample_time_from_json(b["sample_time"]), sample_time())) {
      fail("handshake mismatch: the server's sample time " + b.value("sample_time", json()).dump() +
           " differs from this client's " + sample_time().describe());
    }
    if (const auto* body = dynamic_cast<const RemoteSuperblockBody*>(local_.get())) {
      const std::string server_body_hash = b.value("body_hash", std::string());
      if (server_body_hash != body->body_hash()) {
        fail("parameter hash mismatch: the superblock's inner parameters hash to " + body->body_hash() + " here, to " +
             server_body_hash + " on the server (different aeroblocks versions or reference data on the two sides?)");
      }
    }
  } catch (const TransportError& e) {
    fail(e.what(), e.reason() == TransportError::Reason::kTimeout);
  } catch (const ProtocolError& e) {
    fail(e.what());
  } catch (const json::exception& e) {
    fail(std::string("malformed handshake: ") + e.what());
  }
}

std::size_t RemoteBlock::encode_pending_update() const {
  std::uint8_t* p = request_buffer_.data() + kHeaderSize;
  put_f64(p, update_t_);
  put_i64(p + 8, update_tick_);
  put_f64_array(p + 16, update_inputs_.data(), nu_);
  return 16 + 8 * nu_;
}

void RemoteBlock::round_trip(std::uint16_t flags, std::size_t payload, double t, std::int64_t tick,
                             std::uint64_t step) const {
  FrameHeader h;
  h.length = static_cast<std::uint32_t>(kHeaderSize - kLengthFieldSize + payload);
  h.type = static_cast<std::uint16_t>(MessageType::kStep);
  h.flags = flags;
  h.seq = seq_ + 1;
  h.step = step;
  h.tick = tick;
  h.time = t;
  encode_header(h, request_buffer_.data());
  const bool evaluate = flags & kFlagEvaluate;
  const MessageType expected = evaluate ? MessageType::kOutputs : MessageType::kUpdated;
  const std::size_t reply_payload = evaluate ? 8 * ny_ : 0;
  try {
    channel_->write_all(request_buffer_.data(), kHeaderSize + payload, endpoint_.timeout_s, "the request");
    const FrameHeader r = channel_->read_header(reply_buffer_.data(), endpoint_.timeout_s, "the reply");
    if (r.message_type() == MessageType::kError) {
      if (r.payload_size() > kMaxHandshakePayload) fail("an ERROR reply of " + std::to_string(r.payload_size()) + " bytes: too long");
      std::vector<std::uint8_t> text(r.payload_size());
      channel_->read_exact(text.data(), text.size(), endpoint_.timeout_s, "the ERROR text");
      raise_server_error(text.data(), text.size());
    }
    if (r.message_type() != expected) {
      fail(std::string("malformed reply to request ") + std::to_string(h.seq) + ": expected " + to_string(expected) +
           ", got " + to_string(r.message_type()));
    }
    if (r.seq != h.seq || r.step != h.step || r.tick != h.tick) {
      fail("out-of-sequence reply: sent request " + std::to_string(h.seq) + " (step " + std::to_string(h.step) +
           ", tick " + std::to_string(h.tick) + "), got the reply to request " + std::to_string(r.seq) + " (step " +
           std::to_string(r.step) + ", tick " + std::to_string(r.tick) + ")");
    }
    if (r.payload_size() != reply_payload) {
      fail("malformed reply to request " + std::to_string(h.seq) + ": " + std::to_string(r.payload_size()) +
           " payload bytes, expected " + std::to_string(reply_payload) + " for " + std::to_string(ny_) + " outputs");
    }
    if (reply_payload) channel_->read_exact(reply_buffer_.data() + kHeaderSize, reply_payload, endpoint_.timeout_s, "the reply");
  } catch (const TransportError& e) {
    char at[64];
    std::snprintf(at, sizeof at, " (request %llu, t = %.9g s)", static_cast<unsigned long long>(h.seq), t);
    fail(e.what() + std::string(at), e.reason() == TransportError::Reason::kTimeout);
  } catch (const ProtocolError& e) {
    fail(e.what());
  }
  seq_ = h.seq;
  step_ = step;
}

void RemoteBlock::outputs(const BlockContext& ctx, const BlockOutputs& y) const {
  if (!channel_ || broken_) {
    if (broken_) throw RunError(where() + ": the connection was closed after an earlier error");
    throw RunError(where() + ": not connected (initialize() was not called)");
  }
  std::uint16_t flags = kFlagEvaluate | (ctx.integrating ? kFlagIntegrating : 0);
  std::size_t offset = 0;
  if (pending_update_) {
    flags |= kFlagHasUpdate;
    offset = encode_pending_update();
  }
  std::uint8_t* inputs = request_buffer_.data() + kHeaderSize + offset;
  for (std::size_t p = 0, at = 0; p < u_widths_.size(); ++p) {
    put_f64_array(inputs + 8 * at, ctx.u[p], u_widths_[p]);
    at += u_widths_[p];
  }
  const std::int64_t tick = to_ticks(ctx.t, tick_seconds_);

  // The same request again (no update between, same time bits, flags and inputs) would get the
  // same reply from the deterministic block: reuse it.
  const bool cacheable = !pending_update_;
  std::uint8_t key_head[16];
  put_f64(key_head, ctx.t);
  put_u64(key_head + 8, flags);
  if (cacheable && cache_valid_ && std::memcmp(cached_request_.data(), key_head, 16) == 0 &&
      std::memcmp(cached_request_.data() + 16, inputs, 8 * nu_) == 0) {
    for (std::size_t p = 0, at = 0; p < y_widths_.size(); ++p) {
      std::copy_n(cached_outputs_.data() + at, y_widths_[p], y.y[p]);
      at += y_widths_[p];
    }
    return;
  }

  round_trip(flags, offset + 8 * nu_, ctx.t, tick, step_ + (pending_update_ ? 1 : 0));
  pending_update_ = false;

  get_f64_array(reply_buffer_.data() + kHeaderSize, cached_outputs_.data(), ny_);
  for (std::size_t p = 0, at = 0; p < y_widths_.size(); ++p) {
    std::copy_n(cached_outputs_.data() + at, y_widths_[p], y.y[p]);
    at += y_widths_[p];
  }
  std::memcpy(cached_request_.data(), key_head, 16);
  std::memcpy(cached_request_.data() + 16, inputs, 8 * nu_);
  cache_valid_ = true;
}

void RemoteBlock::discrete_update(const BlockContext& ctx, std::span<double> xd_next) {
  if (!channel_ || broken_) {
    if (broken_) throw RunError(where() + ": the connection was closed after an earlier error");
    throw RunError(where() + ": not connected (initialize() was not called)");
  }
  if (pending_update_) {
    // Two updates with no evaluation between: the first one travels alone.
    round_trip(kFlagHasUpdate, encode_pending_update(), update_t_, update_tick_, step_ + 1);
    pending_update_ = false;
  }
  for (std::size_t p = 0, at = 0; p < u_widths_.size(); ++p) {
    std::copy_n(ctx.u[p], u_widths_[p], update_inputs_.data() + at);
    at += u_widths_[p];
  }
  update_t_ = ctx.t;
  update_tick_ = to_ticks(ctx.t, tick_seconds_);
  pending_update_ = true;
  cache_valid_ = false;
}

void RemoteBlock::finish() {
  if (!channel_) return;
  if (!broken_ && channel_->is_open()) {
    try {
      FrameHeader h;
      h.type = static_cast<std::uint16_t>(MessageType::kShutdown);
      h.seq = seq_ + 1;
      h.step = step_;
      std::uint8_t frame[kHeaderSize];
      h.length = kHeaderSize - kLengthFieldSize;
      encode_header(h, frame);
      const double wait = std::min(endpoint_.timeout_s, 2.0);
      channel_->write_all(frame, sizeof frame, wait, "SHUTDOWN");
      std::vector<std::uint8_t> reply;
      channel_->read_frame(reply, wait, "BYE");  // the server has finished the block
    } catch (const std::exception&) {
      // The run is over; a server that is already gone changes nothing.
    }
  }
  channel_->close();
  channel_.reset();
  pending_update_ = false;
}

}  // namespace aeroblocks::cosim
