#include "server.h"

#include <iostream>
#include <stdexcept>

#include "net_loop.h"
#include "recorder.h"
#include "security.h"
#include "sim_loop.h"

namespace sph::server {

struct Server::Loops {
  Loops(zmq::socket_t router, zmq::socket_t xpub, zmq::socket_t net_pair, zmq::socket_t sim_pair,
        zmq::socket_t net_mesh_pair, zmq::socket_t mesh_pair, const SceneDesc& scene,
        const ServerConfig& config, const net::ServerSecurity* security)
      : net(std::move(router), std::move(xpub), std::move(net_pair), std::move(net_mesh_pair),
            config, security),
        sim(std::move(sim_pair), std::move(mesh_pair), scene, config) {}
  NetLoop net;
  SimLoop sim;
};

namespace {

std::string bind_and_resolve(zmq::socket_t& socket, const std::string& endpoint,
                             std::string_view role) {
  try {
    socket.bind(endpoint);
  } catch (const zmq::error_t& e) {
    throw std::runtime_error("cannot bind the " + std::string(role) + " socket to " + endpoint +
                             ": " + e.what());
  }
  return socket.get(zmq::sockopt::last_endpoint);
}

}  // namespace

Server::Server(const SceneDesc& scene, const ServerConfig& config) : config_(config), context_(1) {
  // Keys before anything else: a remote endpoint without them is refused with the how-to.
  if (auto problem =
          net::check_server_security(config.security, {config.pub_endpoint, config.cmd_endpoint}))
    throw std::runtime_error(*problem);
  if (!config.allow_remote) {
    check_endpoint_is_local(config.pub_endpoint);
    check_endpoint_is_local(config.cmd_endpoint);
  }
  if (!(config.publish_rate > 0 && config.publish_rate <= 1000))
    throw std::runtime_error("publish rate must be in (0, 1000] Hz");
  if (scene.params.particle_count > static_cast<double>(config.max_particles))
    throw std::runtime_error("the scene asks for " +
                             std::to_string(static_cast<long long>(scene.params.particle_count)) +
                             " particles, beyond the limit of " +
                             std::to_string(config.max_particles) + " (--max-particles)");

  // Loads the keys (KeyError names the file) and starts the ZAP handler before any bind.
  security_ =
      std::make_unique<net::ServerSecurity>(context_, config.security, [](const std::string& line) {
        if (line.find(" refused ") != std::string::npos)
          std::cerr << "sph-server: " << line << "\n";
      });

  zmq::socket_t xpub(context_, zmq::socket_type::xpub);
  xpub.set(zmq::sockopt::linger, 0);
  xpub.set(zmq::sockopt::sndhwm, config.subscriber_queue);
  // Every subscription is reported, not only a topic's first: a client that subscribes to the
  // state is sent the last one at once (NetLoop::on_subscription).
  xpub.set(zmq::sockopt::xpub_verbose, 1);
  zmq::socket_t router(context_, zmq::socket_type::router);
  router.set(zmq::sockopt::linger, 0);
  // A command is small (a scene is a few kB of JSON): bigger messages are hostile or broken, and
  // the peer sending one is disconnected before it costs memory.
  router.set(zmq::sockopt::maxmsgsize, std::int64_t{16} << 20);
  router.set(zmq::sockopt::sndhwm, 256);
  security_->configure_publish_socket(xpub);
  security_->configure_command_socket(router);
  pub_endpoint_ = bind_and_resolve(xpub, config.pub_endpoint, "publish");
  cmd_endpoint_ = bind_and_resolve(router, config.cmd_endpoint, "command");

  // The pair between the two threads; a unique name per server so several may share a process.
  const std::string pair_endpoint =
      "inproc://sph-server-threads-" + std::to_string(reinterpret_cast<std::uintptr_t>(this));
  zmq::socket_t net_pair(context_, zmq::socket_type::pair);
  zmq::socket_t sim_pair(context_, zmq::socket_type::pair);
  net_pair.bind(pair_endpoint);
  sim_pair.connect(pair_endpoint);
  // And the mesh worker's own pair (server/mesh_worker.h).
  zmq::socket_t net_mesh_pair(context_, zmq::socket_type::pair);
  zmq::socket_t mesh_pair(context_, zmq::socket_type::pair);
  net_mesh_pair.bind(pair_endpoint + "-mesh");
  mesh_pair.connect(pair_endpoint + "-mesh");
  loops_ = std::make_unique<Loops>(std::move(router), std::move(xpub), std::move(net_pair),
                                   std::move(sim_pair), std::move(net_mesh_pair),
                                   std::move(mesh_pair), scene, config, security_.get());
  if (!config.record.path.empty()) {
    // A recording that cannot start is reported and the server serves without it: the run
    // matters more than its copy (docs/recording.md).
    try {
      rec::RecorderOptions options;
      options.path = config.record.path;
      options.mesh = config.record.mesh;
      options.writer.zstd_level = config.record.zstd_level;
      options.writer.size_limit = config.record.size_limit;
      options.log = [](const std::string& line) {
        std::cerr << "sph-server: " << line << std::endl;
      };
      recorder_ = std::make_unique<rec::Recorder>(std::move(options));
      loops_->net.set_recorder(recorder_.get());
    } catch (const rec::RecordingError& e) {
      std::cerr << "sph-server: not recording: " << e.what() << std::endl;
    }
  }
}

std::string Server::security_description() const {
  return security_->describe();
}

void Server::start() {
  if (sim_thread_.joinable()) return;
  // Sockets move to the threads that own them from here on; thread creation is the memory
  // barrier ZeroMQ asks for when a socket changes threads.
  net_thread_ = std::thread([this] { loops_->net.run(stop_); });
  std::promise<void> done;
  sim_done_ = done.get_future();
  sim_thread_ = std::thread([this, done = std::move(done)]() mutable {
    loops_->sim.run(stop_);
    done.set_value();
  });
}

bool Server::stop(std::optional<std::chrono::milliseconds> grace) {
  stop_.store(true);
  if (net_thread_.joinable()) net_thread_.join();
  if (recorder_) recorder_->stop();  // nothing more is handed to it once the net thread is gone
  if (!sim_thread_.joinable()) return true;
  if (grace && sim_done_.wait_for(*grace) != std::future_status::ready) return false;
  sim_thread_.join();
  return true;
}

Server::~Server() {
  stop();
  loops_.reset();  // close the sockets before the context
}

}  // namespace sph::server
