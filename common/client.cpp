#include "client.h"

#include <utility>
#include <vector>

#include "codec.h"
#include "commands.h"
#include "compact_frame.h"
#include "topics.h"

namespace sph::net {

std::string_view to_string(CommandStatus status) {
  switch (status) {
    case CommandStatus::ok:
      return "ok";
    case CommandStatus::server_error:
      return "server error";
    case CommandStatus::no_server:
      return "no server";
  }
  return "no server";
}

// --- CommandClient -------------------------------------------------------------------------------

CommandClient::CommandClient(zmq::context_t& context, std::string endpoint, Millis timeout,
                             ClientSecurity security)
    : context_(context),
      endpoint_(std::move(endpoint)),
      timeout_(timeout),
      security_(std::move(security)) {
  open_socket();
}

void CommandClient::open_socket() {
  socket_ = zmq::socket_t(context_, zmq::socket_type::dealer);
  // Unsent requests die with the socket: a request that timed out must not reach a server that
  // comes up later and be applied behind the user's back.
  socket_.set(zmq::sockopt::linger, 0);
  security_.configure(socket_);
  socket_.connect(endpoint_);
}

CommandResult CommandClient::send(v1::Command command) {
  const std::uint64_t id = next_request_id_++;
  command.set_protocol_version(kProtocolVersion);
  command.set_request_id(id);
  const std::string bytes = command.SerializeAsString();

  CommandResult result;
  const auto no_reply = [&] {
    result.status = CommandStatus::no_server;
    result.error = "no reply from " + endpoint_ + " within " + std::to_string(timeout_.count()) +
                   " ms (no sph-server there, or it is busy with a long step: allow more time)";
    open_socket();
    return result;
  };
  if (!socket_.send(zmq::buffer(bytes), zmq::send_flags::dontwait)) return no_reply();

  const auto deadline = std::chrono::steady_clock::now() + timeout_;
  while (true) {
    const auto left =
        std::chrono::duration_cast<Millis>(deadline - std::chrono::steady_clock::now());
    if (left.count() < 0) return no_reply();
    zmq::pollitem_t item{socket_.handle(), 0, ZMQ_POLLIN, 0};
    zmq::poll(&item, 1, left);
    if (!(item.revents & ZMQ_POLLIN)) continue;

    // The reply's body is its last frame (the server may echo an envelope before it).
    zmq::message_t part;
    std::string body;
    do {
      if (!socket_.recv(part, zmq::recv_flags::dontwait)) break;
      body.assign(static_cast<const char*>(part.data()), part.size());
    } while (part.more());

    v1::Reply reply;
    if (!reply.ParseFromString(body) || reply.request_id() != id) continue;  // stale or garbage
    result.state = std::move(*reply.mutable_state());
    result.body_id = reply.body_id();
    if (reply.ok()) {
      result.status = CommandStatus::ok;
    } else {
      result.status = CommandStatus::server_error;
      result.code = reply.code();
      result.error = reply.error().empty() ? v1::ErrorCode_Name(reply.code()) : reply.error();
    }
    return result;
  }
}

CommandResult CommandClient::get_state() {
  return send(commands::get_state());
}
CommandResult CommandClient::set(const std::map<std::string, double>& values) {
  return send(commands::set(values));
}
CommandResult CommandClient::restart() {
  return send(commands::restart());
}
CommandResult CommandClient::pause() {
  return send(commands::pause());
}
CommandResult CommandClient::resume() {
  return send(commands::resume());
}
CommandResult CommandClient::step(std::uint32_t count) {
  return send(commands::step(count));
}
CommandResult CommandClient::load_scene_json(std::string json) {
  return send(commands::load_scene_json(std::move(json)));
}
CommandResult CommandClient::add_body(v1::Body body) {
  return send(commands::add_body(std::move(body)));
}
CommandResult CommandClient::remove_body(std::uint32_t id) {
  return send(commands::remove_body(id));
}

// --- Subscriber ----------------------------------------------------------------------------------

Subscriber::Subscriber(zmq::context_t& context, std::string endpoint, int receive_queue,
                       const ClientSecurity& security)
    : endpoint_(std::move(endpoint)), socket_(context, zmq::socket_type::sub) {
  socket_.set(zmq::sockopt::linger, 0);
  socket_.set(zmq::sockopt::rcvhwm, receive_queue);
  security.configure(socket_);
  socket_.connect(endpoint_);
}

void Subscriber::subscribe(std::string_view topic) {
  if (!topics_.insert(std::string(topic)).second) return;
  socket_.set(zmq::sockopt::subscribe, topic);
}

void Subscriber::unsubscribe(std::string_view topic) {
  if (topics_.erase(std::string(topic)) == 0) return;
  socket_.set(zmq::sockopt::unsubscribe, topic);
}

void Subscriber::set_topics(const std::set<std::string>& topics) {
  const std::set<std::string> old = topics_;
  for (const auto& t : old)
    if (!topics.count(t)) unsubscribe(t);
  for (const auto& t : topics) subscribe(t);
}

std::optional<Published> Subscriber::poll(Millis timeout) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (true) {
    zmq::message_t topic, body, extra;
    if (!socket_.recv(topic, zmq::recv_flags::dontwait)) {
      const auto left =
          std::chrono::duration_cast<Millis>(deadline - std::chrono::steady_clock::now());
      if (left.count() <= 0) return std::nullopt;
      zmq::pollitem_t item{socket_.handle(), 0, ZMQ_POLLIN, 0};
      zmq::poll(&item, 1, left);
      if (!(item.revents & ZMQ_POLLIN)) return std::nullopt;
      continue;
    }
    bool two_frames = topic.more();
    if (two_frames) {
      // A multipart message arrives whole, so the body is there already.
      if (!socket_.recv(body, zmq::recv_flags::dontwait)) two_frames = false;
    }
    bool trailing = false;
    while (two_frames && body.more() && socket_.recv(extra, zmq::recv_flags::dontwait)) {
      trailing = true;
      if (!extra.more()) break;
    }
    if (!two_frames || trailing) {
      ++dropped_;
      last_drop_reason_ = "message is not [topic][body]";
      continue;
    }
    if (auto msg = decode(topic.to_string(), body)) return msg;
  }
}

std::optional<Published> Subscriber::decode(std::string topic, const zmq::message_t& body) {
  Published out;
  const auto fail = [&](std::string reason) -> std::optional<Published> {
    ++dropped_;
    last_drop_reason_ = topic + ": " + reason;
    return std::nullopt;
  };
  // A message of another protocol version is refused, not read as if it were ours: the reason
  // names both versions, for a viewer's HUD or sphctl to show.
  const auto version_fail = [&](std::uint32_t version) -> std::optional<Published> {
    return fail("protocol version " + std::to_string(version) + ", this client speaks " +
                std::to_string(kProtocolVersion) +
                " (update the client or the server so that they match)");
  };
  const void* data = body.data();
  const int size = static_cast<int>(body.size());
  bool compact_speed = false;
  int compact_divider = 0;
  if (topic == kTopicParticles || topic == kTopicParticlesSpeed) {
    v1::ParticleFrame frame;
    if (!frame.ParseFromArray(data, size)) return fail("does not parse as ParticleFrame");
    if (frame.protocol_version() != kProtocolVersion) return version_fail(frame.protocol_version());
    if (auto err = check_particle_frame(frame)) return fail(*err);
    out.body = std::move(frame);
  } else if (parse_compact_topic(topic, compact_speed, compact_divider)) {
    // Decoded here into the float32 layout, so that every client reads one kind of frame.
    v1::CompactParticleFrame compact;
    if (!compact.ParseFromArray(data, size)) return fail("does not parse as CompactParticleFrame");
    v1::ParticleFrame frame;
    if (auto err = decode_compact_frame(compact, frame)) return fail(*err);
    if (compact_speed && frame.speed().empty()) return fail("speed topic without speeds");
    if (auto err = check_particle_frame(frame)) return fail(*err);
    out.body = std::move(frame);
    out.compact = true;
  } else if (topic == kTopicCompactMesh) {
    v1::CompactMeshFrame compact;
    if (!compact.ParseFromArray(data, size)) return fail("does not parse as CompactMeshFrame");
    v1::MeshFrame frame;
    if (auto err = decode_compact_mesh(compact, frame)) return fail(*err);
    if (auto err = check_mesh_frame(frame)) return fail(*err);
    out.body = std::move(frame);
    out.compact = true;
  } else if (topic == kTopicMesh) {
    v1::MeshFrame frame;
    if (!frame.ParseFromArray(data, size)) return fail("does not parse as MeshFrame");
    if (frame.protocol_version() != kProtocolVersion) return version_fail(frame.protocol_version());
    if (auto err = check_mesh_frame(frame)) return fail(*err);
    out.body = std::move(frame);
  } else if (topic == kTopicState) {
    v1::State state;
    if (!state.ParseFromArray(data, size)) return fail("does not parse as State");
    if (state.protocol_version() != kProtocolVersion) return version_fail(state.protocol_version());
    out.body = std::move(state);
  } else {
    return fail("unknown topic");
  }
  out.topic = std::move(topic);
  out.bytes = body.size();
  return out;
}

std::map<std::string, Published> Subscriber::drain_latest() {
  std::map<std::string, Published> latest;
  while (auto msg = poll(Millis(0))) {
    std::string topic = msg->topic;
    latest.insert_or_assign(std::move(topic), std::move(*msg));
  }
  return latest;
}

}  // namespace sph::net
