// The shared client side of the protocol: a command client (DEALER) and a subscriber (SUB). sphctl,
// the viewer and the tests all use these, so every client speaks the protocol the same way.
//
// Neither class is thread-safe: like the ZeroMQ sockets they own, each belongs to one thread.
//
// Keeping in step with the server (the clone pattern of the ZeroMQ guide): subscribe to "state"
// first, then get_state(); keep the State with the highest revision and drop older ones. Every
// ParticleFrame carries the revision it was computed with: a frame newer than the State you hold
// means a state message was lost (a slow subscriber's queue drops messages), so ask again.
//
// Commands other than get_state are applied between two simulation steps, so their reply can take
// as long as one step (seconds for a few hundred thousand particles): choose the timeout to match.
#pragma once

#include <chrono>
#include <cstdint>
#include <map>
#include <optional>
#include <set>
#include <string>
#include <string_view>
#include <variant>
#include <zmq.hpp>

#include "security.h"
#include "sph.pb.h"

namespace sph::net {

// What became of a command.
enum class CommandStatus {
  ok,            // the server applied it
  server_error,  // the server refused it: see code and error
  no_server,     // no reply within the timeout (no server, or it is stuck)
};
std::string_view to_string(CommandStatus status);

struct CommandResult {
  CommandStatus status = CommandStatus::no_server;
  v1::ErrorCode code = v1::OK;  // the server's code for server_error
  std::string error;            // what was wrong, for a user to read; empty when ok
  v1::State state;              // the server's state after the command (also after an error)
  std::uint32_t body_id = 0;    // add_body: the new body's id
  bool ok() const { return status == CommandStatus::ok; }
};

class CommandClient {
 public:
  using Millis = std::chrono::milliseconds;

  // Connects lazily: no server needs to be up yet. `context` must outlive the client.
  // `security`: CURVE keys for a server started with --curve-secret (default: plain).
  CommandClient(zmq::context_t& context, std::string endpoint, Millis timeout = Millis(3000),
                ClientSecurity security = {});

  // Sends one command and waits up to the timeout for its reply. Fills protocol_version and
  // request_id. Replies to earlier, timed-out requests are recognised by their id and dropped;
  // after a timeout the socket is rebuilt so nothing stale is queued (the client recovers as soon
  // as a server is back).
  CommandResult send(v1::Command command);

  CommandResult get_state();
  CommandResult set(const std::map<std::string, double>& values);
  CommandResult restart();
  CommandResult pause();
  CommandResult resume();
  CommandResult step(std::uint32_t count);
  CommandResult load_scene_json(std::string json);
  CommandResult add_body(v1::Body body);
  CommandResult remove_body(std::uint32_t id);

  void set_timeout(Millis timeout) { timeout_ = timeout; }
  Millis timeout() const { return timeout_; }
  const std::string& endpoint() const { return endpoint_; }

 private:
  void open_socket();

  zmq::context_t& context_;
  std::string endpoint_;
  Millis timeout_;
  zmq::socket_t socket_;
  std::uint64_t next_request_id_ = 1;
  ClientSecurity security_;  // applied to every socket open_socket() builds
};

// One message from the publish socket.
struct Published {
  std::string topic;
  std::variant<v1::ParticleFrame, v1::MeshFrame, v1::State> body;
  std::size_t bytes = 0;  // size of the serialised body on the wire
  bool compact = false;   // a compact topic's frame or mesh, decoded into the float32 layout
  const v1::ParticleFrame* particles() const { return std::get_if<v1::ParticleFrame>(&body); }
  const v1::MeshFrame* mesh() const { return std::get_if<v1::MeshFrame>(&body); }
  const v1::State* state() const { return std::get_if<v1::State>(&body); }
};

class Subscriber {
 public:
  using Millis = std::chrono::milliseconds;

  // `receive_queue`: messages held for this client before the oldest are dropped (ZeroMQ receive
  // high-water mark). A viewer wants only the latest frame, so the default is small: it bounds the
  // memory a slow client holds (a 100k-particle frame is 1.2 MB).
  // `security`: CURVE keys for a server started with --curve-secret (default: plain).
  Subscriber(zmq::context_t& context, std::string endpoint, int receive_queue = 4,
             const ClientSecurity& security = {});

  // Topics can change at any time (for example the mesh on and off); the server sees it.
  void subscribe(std::string_view topic);
  void unsubscribe(std::string_view topic);
  void set_topics(const std::set<std::string>& topics);
  const std::set<std::string>& topics() const { return topics_; }

  // The next message, waiting at most `timeout` (0: do not wait). Messages with an unknown topic,
  // bytes that do not parse, another protocol version, or arrays that do not match their counts
  // are dropped and counted.
  // Compact frames ("compact/..." topics) arrive decoded as ParticleFrame with `compact` set; a
  // corrupt, truncated or other-version one is dropped with its reason (last_drop_reason).
  std::optional<Published> poll(Millis timeout = Millis(0));

  // Everything queued now, keeping only the newest message per topic (what a viewer draws).
  std::map<std::string, Published> drain_latest();

  std::uint64_t dropped() const { return dropped_; }
  const std::string& last_drop_reason() const { return last_drop_reason_; }
  const std::string& endpoint() const { return endpoint_; }

 private:
  std::optional<Published> decode(std::string topic, const zmq::message_t& body);

  std::string endpoint_;
  zmq::socket_t socket_;
  std::set<std::string> topics_;
  std::uint64_t dropped_ = 0;
  std::string last_drop_reason_;
};

}  // namespace sph::net
