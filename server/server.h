// sph-server as a library: binds the sockets, then runs the simulation thread and the network
// thread until stop(). main.cpp adds the command line and signals; tests and benchmarks can use
// this directly.
#pragma once

#include <atomic>
#include <chrono>
#include <future>
#include <memory>
#include <optional>
#include <string>
#include <thread>
#include <zmq.hpp>

#include "sph/scene.h"
#include "server_config.h"

namespace sph::net {
class ServerSecurity;
}
namespace sph::rec {
class Recorder;
}

namespace sph::server {

class Server {
 public:
  // Builds the scene and binds both endpoints. Throws std::runtime_error (naming the endpoint or
  // the problem) when an endpoint is not local without allow_remote, a bind fails, or the scene is
  // refused.
  Server(const SceneDesc& scene, const ServerConfig& config);
  ~Server();  // stops and joins
  Server(const Server&) = delete;
  Server& operator=(const Server&) = delete;

  // The endpoints actually bound (a `*` port resolved to the port the system chose).
  const std::string& pub_endpoint() const { return pub_endpoint_; }
  const std::string& cmd_endpoint() const { return cmd_endpoint_; }

  // "open (...)" or "CURVE, server key ..., N steering keys, M watch-only keys".
  std::string security_description() const;

  void start();
  // Asks both threads to stop and waits up to `grace` for the simulation thread (a step in
  // progress is never interrupted). Returns false when the step is still running then: the caller
  // may end the process without waiting for it. Without a grace period it waits for the step.
  bool stop(std::optional<std::chrono::milliseconds> grace = std::nullopt);

 private:
  ServerConfig config_;
  zmq::context_t context_;
  // After the context, before the sockets: its ZAP handler must outlive them and die before the
  // context does.
  std::unique_ptr<net::ServerSecurity> security_;
  std::string pub_endpoint_, cmd_endpoint_;
  std::atomic<bool> stop_{false};
  struct Loops;
  std::unique_ptr<Loops> loops_;
  std::unique_ptr<rec::Recorder> recorder_;  // --record; null when off or when it failed to start
  std::thread sim_thread_, net_thread_;
  std::future<void> sim_done_;  // ready once the simulation thread has left its loop
};

}  // namespace sph::server
