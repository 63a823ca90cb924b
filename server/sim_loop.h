// The simulation thread: steps the fluid as fast as it can (or paced to real time), applies
// commands between two steps, and hands particle frames, state and replies to the network thread
// at their own rates, and snapshots of the particles to the mesh worker (server/mesh_worker.h),
// which builds meshes beside it. It never waits for a client or for a mesh.
#pragma once

#include <atomic>
#include <chrono>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>
#include <zmq.hpp>

#include "mesh_worker.h"
#include "server_config.h"
#include "sim_state.h"
#include "sph/surface_mesh.h"

namespace sph::server {

class SimLoop {
 public:
  // `pair`: this thread's end of the inproc pair to the network thread; `mesh_pair`: the mesh
  // worker's end of its own pair to the network thread (used by the worker thread only).
  SimLoop(zmq::socket_t pair, zmq::socket_t mesh_pair, const SceneDesc& scene,
          const ServerConfig& config);
  ~SimLoop();
  void run(const std::atomic<bool>& stop);

 private:
  using Clock = std::chrono::steady_clock;

  void iterate(const std::atomic<bool>& stop);  // one step (or one wait) and what is due after
  void recover(const std::string& what);        // after an exception: pause and tell clients
  // Handles queued messages; waits up to `until` for the first one when `wait` is true.
  void receive(bool wait, Clock::time_point until);
  void handle(std::vector<zmq::message_t>& parts);
  void handle_command(std::uint64_t ticket, const zmq::message_t& body);
  void step_once();
  void publish_due(Clock::time_point now);
  void offer_mesh();  // a snapshot to the mesh worker, when it is idle
  void publish_particles();
  void publish(std::string_view topic, zmq::message_t body);
  void publish_state();
  void send_snapshot();  // the state for get_state, not published
  void send_reply(std::uint64_t ticket, const v1::Reply& reply);
  void reset_pacing();
  void update_step_rate(Clock::time_point now);
  Clock::time_point next_wake() const;

  zmq::socket_t pair_;
  SimState state_;
  ServerConfig config_;
  std::uint32_t wants_ = 0;
  std::uint64_t sequence_ = 0;  // publish ticks (ParticleFrame.sequence)

  zmq::socket_t mesh_pair_;
  std::unique_ptr<MeshWorker> mesh_worker_;  // from run() on
  v1::ParticleFrame frame_;  // reused: its buffers keep their capacity between frames
  v1::CompactParticleFrame compact_;
  std::vector<float> speeds_;

  Clock::time_point next_frame_;
  Clock::time_point next_mesh_;
  Clock::time_point last_snapshot_;
  Clock::time_point rate_window_start_;
  std::uint64_t rate_window_steps_ = 0;
  // Real-time pacing: the wall time and simulated time of the last reset.
  Clock::time_point pace_wall_;
  double pace_sim_ = 0;
};

}  // namespace sph::server
