#include "sim_loop.h"

#include <omp.h>

#include <algorithm>
#include <array>
#include <iostream>
#include <iterator>
#include <zmq_addon.hpp>

#include "command_handler.h"
#include "frame_builder.h"
#include "reply.h"
#include "thread_messages.h"
#include "topics.h"

namespace sph::server {

namespace tm = thread_msg;

namespace {
std::chrono::nanoseconds period_of(double hz) {
  return std::chrono::nanoseconds(static_cast<std::int64_t>(1e9 / hz));
}
double ms_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}
}  // namespace

SimLoop::SimLoop(zmq::socket_t pair, zmq::socket_t mesh_pair, const SceneDesc& scene,
                 const ServerConfig& config)
    : pair_(std::move(pair)),
      state_(scene, config.max_particles, config.parameters, config.scene_dir),
      config_(config),
      mesh_pair_(std::move(mesh_pair)) {
  state_.paused = config.start_paused;
}

SimLoop::~SimLoop() = default;  // the worker joins before its socket closes

void SimLoop::run(const std::atomic<bool>& stop) {
  // OpenMP's thread count belongs to the calling thread, so set it here, not in main.
  if (config_.threads > 0) omp_set_num_threads(config_.threads);
  // The worker thread is the only user of mesh_pair_ from here on (thread creation is the memory
  // barrier ZeroMQ asks for when a socket changes threads).
  mesh_worker_ = std::make_unique<MeshWorker>(
      [this](std::uint64_t generation, std::string_view topic, zmq::message_t body) {
        tm::send(mesh_pair_, tm::kWorkerPublish, tm::pack_u64(generation),
                 zmq::message_t(topic.data(), topic.size()), std::move(body));
      },
      config_.threads);
  mesh_worker_->set_generation(state_.generation);
  const auto now = Clock::now();
  next_frame_ = next_mesh_ = rate_window_start_ = now;
  reset_pacing();
  publish_state();

  while (!stop.load(std::memory_order_relaxed)) {
    try {
      iterate(stop);
    } catch (const std::exception& e) {
      recover(e.what());
    }
  }
}

void SimLoop::iterate(const std::atomic<bool>& stop) {
  receive(false, Clock::now());
  const bool stepping = !state_.paused || state_.steps_remaining > 0;
  if (stepping) {
    step_once();
    if (config_.realtime) {
      // Wait until the wall clock catches up with the simulated time; commands still get in.
      const auto due =
          pace_wall_ + std::chrono::duration_cast<Clock::duration>(
                           std::chrono::duration<double>(state_.sim.time() - pace_sim_));
      if (Clock::now() - due > std::chrono::milliseconds(250)) reset_pacing();  // cannot keep up
      while (Clock::now() < due && !stop.load(std::memory_order_relaxed))
        receive(true, std::min(due, next_wake()));
    }
  }
  update_step_rate(Clock::now());
  publish_due(Clock::now());
  if (!stepping && !stop.load(std::memory_order_relaxed)) {
    // Paused: sleep until a command arrives or a frame is due (frames keep going out so that
    // viewers joining now see the fluid), at most 100 ms so that a stop is seen promptly.
    receive(true, std::min(next_wake(), Clock::now() + std::chrono::milliseconds(100)));
  }
}

void SimLoop::recover(const std::string& what) {
  // A step or a mesh build failed (out of memory, or a bug): keep the server up, stop stepping,
  // and tell the clients; a restart or a smaller scene is the user's way on.
  std::cerr << "sph-server: simulation stopped after an error: " << what << std::endl;
  state_.paused = true;
  state_.steps_remaining = 0;
  if (state_.step_ticket) {
    v1::Reply reply =
        make_reply(state_.step_request_id, ReplyError{v1::BAD_STATE, "step failed: " + what});
    *reply.mutable_state() = make_state(state_);
    send_reply(*state_.step_ticket, reply);
    state_.step_ticket.reset();
  }
  ++state_.revision;
  publish_state();
}

SimLoop::Clock::time_point SimLoop::next_wake() const {
  // A mesh due while the worker still builds the last one waits for the next frame tick.
  const bool mesh = (wants_ & tm::kWantAnyMesh) && mesh_worker_ && mesh_worker_->idle();
  return mesh ? std::min(next_frame_, next_mesh_) : next_frame_;
}

void SimLoop::update_step_rate(Clock::time_point now) {
  // Steps per second over windows of at least a second (0 while paused).
  const double window = std::chrono::duration<double>(now - rate_window_start_).count();
  if (window < 1.0) return;
  state_.steps_per_second = rate_window_steps_ / window;
  rate_window_steps_ = 0;
  rate_window_start_ = now;
}

void SimLoop::reset_pacing() {
  pace_wall_ = Clock::now();
  pace_sim_ = state_.sim.time();
}

void SimLoop::receive(bool wait, Clock::time_point until) {
  while (true) {
    std::vector<zmq::message_t> parts;
    if (!zmq::recv_multipart(pair_, std::back_inserter(parts), zmq::recv_flags::dontwait)) {
      if (!wait) return;
      const auto left = std::chrono::ceil<std::chrono::milliseconds>(until - Clock::now());
      if (left.count() <= 0) return;
      zmq::pollitem_t item{pair_.handle(), 0, ZMQ_POLLIN, 0};
      zmq::poll(&item, 1, left);
      if (!(item.revents & ZMQ_POLLIN)) return;
      wait = false;  // handle what came, and everything queued behind it, then return
      continue;
    }
    handle(parts);
  }
}

void SimLoop::handle(std::vector<zmq::message_t>& parts) {
  if (parts.empty()) return;
  const std::string_view tag = parts[0].to_string_view();
  if (tag == tm::kWants && parts.size() == 2 && parts[1].size() == sizeof wants_) {
    const std::uint32_t before = wants_;
    tm::unpack_u32(parts[1], wants_);
    if ((wants_ & tm::kWantAnyMesh) && !(before & tm::kWantAnyMesh)) next_mesh_ = Clock::now();
    if (!(wants_ & tm::kWantAnyMesh)) state_.mesh_ms = 0;  // nobody wants meshes: none are built
    if (!(wants_ & tm::kWantCompactAny)) state_.compact_ms = 0;
  } else if (tag == tm::kCommand && parts.size() == 3) {
    std::uint64_t ticket = 0;
    if (tm::unpack_u64(parts[1], ticket)) handle_command(ticket, parts[2]);
  }
}

void SimLoop::handle_command(std::uint64_t ticket, const zmq::message_t& body) {
  v1::Command command;
  // The network thread has parsed it once already; a failure here cannot happen, but if it did
  // the client still gets an answer.
  if (!command.ParseFromArray(body.data(), static_cast<int>(body.size()))) {
    v1::Reply reply = make_reply(0, ReplyError{v1::MALFORMED, "command does not parse"});
    *reply.mutable_state() = make_state(state_);
    send_reply(ticket, reply);
    return;
  }
  const std::uint64_t generation = state_.generation;
  CommandOutcome outcome = server::handle_command(command, state_);
  if (state_.generation != generation) {
    // A restart or a new scene: meshes of the old particles are stale from now on. The network
    // thread hears of it before the State that announces the change.
    if (mesh_worker_) mesh_worker_->set_generation(state_.generation);
    tm::send(pair_, tm::kGeneration, tm::pack_u64(state_.generation));
  }
  if (outcome.deferred) {
    state_.step_ticket = ticket;
    state_.step_request_id = command.request_id();
    return;
  }
  // State first, then the reply: the network thread then answers a get_state that follows this
  // reply with the new state.
  if (outcome.changed)
    publish_state();
  else if (outcome.moved)
    send_snapshot();
  send_reply(ticket, outcome.reply);
  if (outcome.changed) {
    // A rebuilt scene, a resumed run or new values start the real-time clock afresh.
    reset_pacing();
    // Frames reflect the change at once rather than at the next tick.
    next_frame_ = Clock::now();
  }
}

void SimLoop::step_once() {
  state_.sim.step();
  ++rate_window_steps_;
  const auto now = Clock::now();
  if (now - last_snapshot_ >= period_of(config_.publish_rate)) send_snapshot();
  if (state_.steps_remaining > 0 && --state_.steps_remaining == 0 && state_.step_ticket) {
    v1::Reply reply = make_reply(state_.step_request_id);
    *reply.mutable_state() = make_state(state_);
    send_snapshot();
    send_reply(*state_.step_ticket, reply);
    state_.step_ticket.reset();
    next_frame_ = now;  // show where the steps ended
  }
}

void SimLoop::publish_due(Clock::time_point now) {
  if (now >= next_frame_) {
    next_frame_ += period_of(config_.publish_rate);
    if (next_frame_ < now) next_frame_ = now + period_of(config_.publish_rate);
    ++sequence_;
    if (mesh_worker_) {
      state_.mesh_frames = mesh_worker_->frames();
      if (wants_ & tm::kWantAnyMesh) state_.mesh_ms = mesh_worker_->last_ms();
    }
    if (wants_ & (tm::kWantPlain | tm::kWantSpeed | tm::kWantCompactAny)) {
      const auto t0 = Clock::now();
      publish_particles();
      state_.publish_ms = ms_since(t0);
    }
  }
  if ((wants_ & tm::kWantAnyMesh) && now >= next_mesh_ && mesh_worker_ && mesh_worker_->idle()) {
    const auto period = period_of(state_.server.mesh_rate);
    next_mesh_ += period;
    if (next_mesh_ < now) next_mesh_ = now + period;
    offer_mesh();
  }
}

void SimLoop::offer_mesh() {
  // Only the copy happens here (12 bytes a particle); the marching cubes run on the worker.
  MeshSnapshot& snap = mesh_worker_->snapshot();
  const Simulation& sim = state_.sim;
  snap.generation = state_.generation;
  snap.frame = sim.frame();
  snap.sim_time = sim.time();
  const float* xyz = sim.particles().position_data();
  snap.positions.assign(xyz, xyz + 3 * sim.particles().size());
  snap.settings = mesh_settings(state_);
  snap.plain = wants_ & tm::kWantMesh;
  snap.compact = wants_ & tm::kWantCompactMesh;
  mesh_worker_->submit();
}

void SimLoop::publish_particles() {
  // Each form is built only when a subscriber wants it and once for all of them; the compact
  // forms of one tick go to every rate divider that is due (sequence_ a multiple of it).
  const bool plain = wants_ & tm::kWantPlain, speed = wants_ & tm::kWantSpeed;
  std::uint32_t compact_due[2] = {0, 0};  // divider indices due, [positions only, with speed]
  for (int s = 0; s < 2; ++s)
    for (std::size_t j = 0; j < net::kCompactDividers.size(); ++j)
      if ((wants_ & tm::want_compact(s == 1, j)) && sequence_ % net::kCompactDividers[j] == 0)
        compact_due[s] |= 1u << j;
  if (!plain && !speed && !compact_due[0] && !compact_due[1]) return;
  if (!build_particle_frame(state_, frame_, plain || speed)) {
    std::cerr << "sph-server: frame " << state_.sim.frame()
              << " holds a non-finite position; not published\n";
    return;
  }
  frame_.set_sequence(sequence_);
  if (speed || compact_due[1]) compute_speeds(state_, speeds_);
  if (plain) publish(net::kTopicParticles, serialise(frame_));
  if (speed) {
    add_speed(speeds_, frame_);
    publish(net::kTopicParticlesSpeed, serialise(frame_));
  }
  if (!compact_due[0] && !compact_due[1]) return;
  const auto t0 = Clock::now();
  build_compact_frame(state_, frame_, compact_);
  const auto send_to = [&](bool with_speed, std::uint32_t due) {
    zmq::message_t body = serialise(compact_);
    for (std::size_t j = 0; j < net::kCompactDividers.size(); ++j) {
      if (!(due & (1u << j))) continue;
      zmq::message_t shared;
      shared.copy(body);  // shares the buffer: one encoding for every rate
      publish(net::compact_topic(with_speed, net::kCompactDividers[j]), std::move(shared));
    }
  };
  if (compact_due[0]) send_to(false, compact_due[0]);
  if (compact_due[1]) {
    add_compact_speed(speeds_, compact_);
    send_to(true, compact_due[1]);
  }
  state_.compact_ms = ms_since(t0);
}

void SimLoop::publish(std::string_view topic, zmq::message_t body) {
  tm::send(pair_, tm::kPublish, zmq::message_t(topic.data(), topic.size()), std::move(body));
}

void SimLoop::publish_state() {
  publish(net::kTopicState, serialise(make_state(state_)));
  last_snapshot_ = Clock::now();
}

void SimLoop::send_snapshot() {
  tm::send(pair_, tm::kSnapshot, serialise(make_state(state_)));
  last_snapshot_ = Clock::now();
}

void SimLoop::send_reply(std::uint64_t ticket, const v1::Reply& reply) {
  tm::send(pair_, tm::kReply, tm::pack_u64(ticket), serialise(reply));
}

}  // namespace sph::server
