// The network thread: owns the client-facing sockets (ROUTER for commands, XPUB for frames) and
// its end of the pair to the simulation thread. It never touches the simulation: it checks that a
// command parses, forwards it, routes the reply back, forwards publications, and tells the
// simulation thread which topics have subscribers.
#pragma once

#include <atomic>
#include <cstdint>
#include <map>
#include <set>
#include <string>
#include <vector>
#include <zmq.hpp>

#include "recorder.h"
#include "security.h"
#include "server_config.h"
#include "sph.pb.h"

namespace sph::server {

// The frames the subscriptions ask the simulation thread to build (thread_msg::WantBits).
std::uint32_t wants_from(const std::set<std::string>& subscriptions);

class NetLoop {
 public:
  // `security` (may be null: everyone steers) tells watch-only clients from steering ones.
  // `mesh_pair`: the network end of the mesh worker's pair (server/mesh_worker.h).
  NetLoop(zmq::socket_t router, zmq::socket_t xpub, zmq::socket_t pair, zmq::socket_t mesh_pair,
          const ServerConfig& config, const net::ServerSecurity* security = nullptr);
  void run(const std::atomic<bool>& stop);
  // Also hands what it publishes to `recorder` (may be null), and asks for the topics it records.
  void set_recorder(rec::Recorder* recorder) { recorder_ = recorder; }

 private:
  void on_command();
  void on_subscription();
  void on_simulation();
  void on_mesh_worker();
  void forward(zmq::message_t& topic, zmq::message_t& body);  // to the recorder and the XPUB
  void reply_now(std::vector<zmq::message_t> envelope, std::uint64_t request_id, v1::ErrorCode code,
                 const std::string& error, bool may_steer = true);
  void send_wants();

  zmq::socket_t router_;
  zmq::socket_t xpub_;
  zmq::socket_t pair_;
  zmq::socket_t mesh_pair_;
  ServerConfig config_;
  std::uint64_t generation_ = 0;  // the latest scene generation the simulation thread announced

  std::uint64_t next_ticket_ = 1;
  std::map<std::uint64_t, std::vector<zmq::message_t>> pending_;  // ticket -> reply envelope
  std::set<std::string> subscriptions_;  // as the XPUB reports them (each topic once)
  std::uint32_t wants_ = 0;
  const net::ServerSecurity* security_ = nullptr;
  std::set<std::uint64_t> watch_only_tickets_;  // their replies say may_steer = false
  std::string last_state_;  // the latest State from the simulation thread, for get_state
  rec::Recorder* recorder_ = nullptr;
};

}  // namespace sph::server
