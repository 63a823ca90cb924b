#include "viewer_session.h"

#include <algorithm>
#include <map>
#include <utility>

#include "commands.h"
#include "topics.h"

namespace sph::viewer {

std::string_view to_string(ConnectionState state) {
  switch (state) {
    case ConnectionState::connecting:
      return "connecting";
    case ConnectionState::connected:
      return "connected";
    case ConnectionState::disconnected:
      return "disconnected";
  }
  return "disconnected";
}

std::set<std::string> viewer_topics(bool mesh_visible, bool colour_by_speed) {
  std::set<std::string> topics{std::string(net::kTopicState)};
  topics.insert(std::string(colour_by_speed ? net::kTopicParticlesSpeed : net::kTopicParticles));
  if (mesh_visible) topics.insert(std::string(net::kTopicMesh));
  return topics;
}

std::set<std::string> viewer_topics(DrawMode mode, bool colour_by_speed) {
  return viewer_topics(mode == DrawMode::mesh, colour_by_speed && mode != DrawMode::surface);
}

std::set<std::string> viewer_topics(DrawMode mode, bool colour_by_speed, const FrameChoice& choice,
                                    bool compact_mesh) {
  if (!choice.compact) return viewer_topics(mode, colour_by_speed);
  std::set<std::string> topics{std::string(net::kTopicState)};
  topics.insert(net::compact_topic(colour_by_speed && mode != DrawMode::surface, choice.divider));
  if (mode == DrawMode::mesh)
    topics.insert(std::string(compact_mesh ? net::kTopicCompactMesh : net::kTopicMesh));
  return topics;
}

namespace {
bool is_particle_topic(std::string_view topic) {
  bool speed = false;
  int divider = 0;
  return topic == net::kTopicParticles || topic == net::kTopicParticlesSpeed ||
         net::parse_compact_topic(topic, speed, divider);
}
int valid_divider(int d) {
  for (int v : net::kCompactDividers)
    if (v == d) return d;
  return 1;
}
}  // namespace

ViewerSession::ViewerSession(SessionSettings settings)
    : settings_(std::move(settings)),
      context_(1),
      subscriber_(context_, settings_.pub_endpoint, 4, settings_.security),
      choice_(settings_.frames) {
  choice_.divider = valid_divider(choice_.divider);
  // Subscribe first, then ask: no state change can fall between the two.
  resubscribe();
  commands_ = std::make_unique<CommandWorker>(context_, settings_.cmd_endpoint,
                                              settings_.command_timeout, settings_.security);
  ask_state();
}

ViewerSession::~ViewerSession() = default;

void ViewerSession::resubscribe() {
  FrameChoice effective = choice_;
  effective.compact = compact_subscribed();
  subscriber_.set_topics(
      viewer_topics(draw_mode_, colour_by_speed_, effective, !server_lacks_compact_mesh_));
  link_.compact = effective.compact;
  link_.divider = effective.compact ? choice_.divider : 1;
  last_sequence_.reset();  // a new stream: its first frame starts the count afresh
}

void ViewerSession::set_frame_choice(const FrameChoice& choice) {
  FrameChoice next = choice;
  next.divider = valid_divider(next.divider);
  if (next.compact == choice_.compact && next.divider == choice_.divider &&
      next.auto_rate == choice_.auto_rate)
    return;
  choice_ = next;
  resubscribe();
}

void ViewerSession::count_link(const net::Published& msg, Clock::time_point now) {
  bytes_in_window_ += msg.bytes;
  if (now - bytes_window_start_ >= std::chrono::seconds(1)) {
    const double s = std::chrono::duration<double>(now - bytes_window_start_).count();
    link_.bytes_per_second = bytes_window_start_ == Clock::time_point{} ? 0 : bytes_in_window_ / s;
    bytes_window_start_ = now;
    bytes_in_window_ = 0;
  }
  const auto* frame = msg.particles();
  if (!frame || msg.topic != subscribed_particle_topic()) return;
  ++link_.frames_received;
  ++window_received_;
  const std::uint64_t seq = frame->sequence();
  const std::uint64_t step = static_cast<std::uint64_t>(link_.divider);
  if (last_sequence_ && seq > *last_sequence_ + step) {
    // Ticks of this stream that never came: the server's queue for us overflowed (a slow link).
    const std::uint64_t missed = (seq - *last_sequence_) / step - 1;
    link_.frames_missed += missed;
    window_missed_ += missed;
    last_miss_ = now;
  }
  last_sequence_ = seq;  // backwards (a restarted server) simply starts again
}

void ViewerSession::adapt_rate(Clock::time_point now) {
  // Float32 frames that the link drops give way to compact ones (lower precision, a quarter of
  // the bytes); compact frames that it drops, to every second frame (a lower rate).
  if (!choice_.auto_rate) return;
  const bool float32 = !choice_.compact && !server_lacks_compact_;
  if (!float32 && !compact_subscribed()) return;
  if (rate_window_start_ == Clock::time_point{}) rate_window_start_ = last_miss_ = now;
  if (now - rate_window_start_ < settings_.rate_window) return;
  const std::uint64_t expected = window_received_ + window_missed_;
  const bool lossy =
      expected >= 4 && window_missed_ > settings_.miss_share * static_cast<double>(expected);
  if (float32) {
    rate_window_start_ = now;
    window_received_ = window_missed_ = 0;
    if (!lossy) return;
    choice_.compact = true;
    choice_.divider = 1;
    last_miss_ = now;
    link_.note =
        "float32 frames were missed: receiving compact frames (--fixed-rate keeps float32)";
    resubscribe();
    return;
  }
  int divider = choice_.divider;
  if (lossy && divider < net::kCompactDividers.back()) {
    divider *= 2;  // the link cannot carry this rate: ask for half as many frames
    last_miss_ = now;
  } else if (!lossy && divider > 1 && now - last_miss_ >= settings_.raise_after) {
    divider /= 2;  // a quiet spell: try the faster rate again
    last_miss_ = now;
  }
  rate_window_start_ = now;
  window_received_ = window_missed_ = 0;
  if (divider != choice_.divider) {
    choice_.divider = divider;
    resubscribe();
  }
}

void ViewerSession::set_draw_mode(DrawMode mode) {
  if (mode == draw_mode_) return;
  draw_mode_ = mode;
  // A mesh shown after switching back on must be a new one, not the one from minutes ago.
  if (mode != DrawMode::mesh) mesh_.reset();
  resubscribe();
}

void ViewerSession::set_mesh_visible(bool visible) {
  set_draw_mode(visible ? DrawMode::mesh : DrawMode::particles);
}

void ViewerSession::set_colour_by_speed(bool on) {
  if (on == colour_by_speed_) return;
  colour_by_speed_ = on;
  resubscribe();
}

void ViewerSession::ask_state() {
  commands_->submit(CommandPurpose::get_state, sph::net::commands::get_state());
  last_asked_ = Clock::now();
}

ConnectionState ViewerSession::connection(Clock::time_point now) const {
  if (!last_heard_) return ConnectionState::connecting;
  return now - *last_heard_ <= settings_.silence_limit ? ConnectionState::connected
                                                       : ConnectionState::disconnected;
}

void ViewerSession::update(Clock::time_point now) {
  if (connection(now) == ConnectionState::disconnected) fresh_connection_ = true;
  take_published(now);
  take_replies(now);
  send_waiting_move();
  // Heartbeat: a quiet server (paused, or gone) is asked for its state, one question at a time.
  const bool quiet = !last_heard_ || now - *last_heard_ >= settings_.heartbeat;
  if (quiet && now - last_asked_ >= settings_.heartbeat &&
      commands_->outstanding(CommandPurpose::get_state) == 0)
    ask_state();
}

void ViewerSession::take_published(Clock::time_point now) {
  // Every message counts for the link figures; only the newest of each topic is kept.
  std::map<std::string, net::Published> latest;
  while (auto msg = subscriber_.poll(net::Subscriber::Millis(0))) {
    count_link(*msg, now);
    std::string topic = msg->topic;
    latest.insert_or_assign(std::move(topic), std::move(*msg));
  }
  adapt_rate(now);
  if (latest.empty()) return;
  const bool was_fresh = fresh_connection_;
  last_heard_ = now;

  // Right after switching colour, encoding or rate, several particle topics may be queued: the one
  // subscribed to now wins, the others only fill in until it comes.
  auto it = latest.find(subscribed_particle_topic());
  if (it == latest.end())
    it = std::find_if(latest.begin(), latest.end(),
                      [](const auto& kv) { return is_particle_topic(kv.first); });
  if (it != latest.end()) {
    if (auto* frame = std::get_if<sph::v1::ParticleFrame>(&it->second.body)) {
      // A step counter and a revision that both went backwards mean a server restarted within the
      // silence limit (a frame merely computed before the latest change has an older revision
      // but a newer step counter; a Restart command resets the counter but not the revision).
      if (particles_ && frame->frame() < particles_->frame() &&
          frame->revision() < sliders_.revision())
        fresh_connection_ = true;
      particles_ = std::move(*frame);
      ++particle_generation_;
      apply_poses(particles_->bodies(), bodies_);
    }
  }
  // The compact mesh arrives decoded into the float32 layout; either topic fills the mesh.
  for (std::string_view topic : {net::kTopicMesh, net::kTopicCompactMesh}) {
    auto m = latest.find(std::string(topic));
    if (m == latest.end() || !mesh_visible()) continue;
    if (auto* frame = std::get_if<sph::v1::MeshFrame>(&m->second.body)) {
      mesh_ = std::move(*frame);
      ++mesh_generation_;
    }
  }
  if (auto s = latest.find(std::string(net::kTopicState)); s != latest.end())
    if (const auto* state = s->second.state()) take_state(*state, false);

  // Back from silence (or a new server): ask at once instead of waiting for the heartbeat.
  if ((was_fresh || fresh_connection_) && commands_->outstanding(CommandPurpose::get_state) == 0)
    ask_state();
}

std::string ViewerSession::subscribed_particle_topic() const {
  const bool speeds = speeds_subscribed();
  if (compact_subscribed()) return net::compact_topic(speeds, choice_.divider);
  return std::string(speeds ? net::kTopicParticlesSpeed : net::kTopicParticles);
}

void ViewerSession::take_state(const sph::v1::State& state, bool from_reply) {
  // A server whose State names no compact format we read (an older one, or a newer format) gets
  // asked for float32 frames instead, and the HUD says why.
  // Compact meshes likewise (a server may offer compact frames but no compact meshes).
  const bool lacks = state.compact_format_version() != net::kCompactFormatVersion;
  const bool lacks_mesh = state.compact_mesh_format_version() != net::kCompactMeshFormatVersion;
  if (lacks != server_lacks_compact_ || lacks_mesh != server_lacks_compact_mesh_) {
    server_lacks_compact_ = lacks;
    server_lacks_compact_mesh_ = lacks_mesh;
    if (!choice_.compact)
      ;  // float32 chosen: nothing to say, but adapt_rate knows whether compact is on offer
    else if (lacks)
      link_.note = "server offers compact frames v" +
                   std::to_string(state.compact_format_version()) +
                   " (0: none), this viewer reads v" + std::to_string(net::kCompactFormatVersion) +
                   ": receiving float32";
    else if (lacks_mesh)
      link_.note = "server offers compact meshes v" +
                   std::to_string(state.compact_mesh_format_version()) +
                   " (0: none), this viewer reads v" +
                   std::to_string(net::kCompactMeshFormatVersion) + ": float32 meshes";
    else
      link_.note.clear();
    if (choice_.compact) resubscribe();
  }
  // The state topic of one server is in order, so a revision going backwards there means a new
  // server; a reply may be overtaken by a published state and is then simply stale. may_steer is
  // per client: the slider model takes it from replies only (StateSource).
  const bool backwards = sliders_.has_state() && state.revision() < sliders_.revision();
  const StateSource source = from_reply ? StateSource::reply : StateSource::published;
  bool reset = false;
  if (fresh_connection_ && from_reply) {
    sliders_.reset_state(state, source);
    fresh_connection_ = false;
    reset = true;
  } else if (backwards && !from_reply) {
    sliders_.reset_state(state, source);
    reset = true;
  } else {
    sliders_.apply_state(state, source);
  }
  // Shapes change only with a revision; a stale reply (an older revision) keeps the newer ones.
  if (reset || state.revision() > body_shapes_revision_) {
    bodies_ = bodies_from_state(state);
    if (particles_) apply_poses(particles_->bodies(), bodies_);
    body_shapes_revision_ = state.revision();
    ++body_shapes_generation_;
  }
}

void ViewerSession::take_replies(Clock::time_point now) {
  for (auto& done : commands_->take_finished()) {
    if (done.purpose == CommandPurpose::move_body) {
      // A drag's moves: their state says nothing new (no revision); a refusal shows in the panel.
      if (done.result.status != net::CommandStatus::no_server) last_heard_ = now;
      last_command_error_ = done.result.ok() ? "" : done.result.error;
      continue;
    }
    const net::CommandResult& r = done.result;
    const bool answered = r.status != net::CommandStatus::no_server;
    if (answered) last_heard_ = now;
    if (done.purpose == CommandPurpose::set)
      sliders_.set_replied(done.parameter, r.ok(), r.error, answered ? &r.state : nullptr);
    else if (answered)
      take_state(r.state, true);
    // A heartbeat that times out says nothing new; a failed set shows beside its slider; any
    // other command of the user's that fails is shown under the panel's buttons.
    if (done.purpose != CommandPurpose::get_state && done.purpose != CommandPurpose::set)
      last_command_error_ = r.ok() ? "" : r.error;
  }
}

void ViewerSession::commit_slider(std::size_t i) {
  auto request = sliders_.commit(i);
  if (!request) return;
  commands_->submit(CommandPurpose::set,
                    sph::net::commands::set(request->parameter, request->value),
                    request->parameter);
}

void ViewerSession::restart() {
  if (sliders_.read_only()) return;
  commands_->submit(CommandPurpose::restart, sph::net::commands::restart());
}

void ViewerSession::toggle_pause() {
  if (sliders_.read_only()) return;
  if (sliders_.paused())
    commands_->submit(CommandPurpose::resume, sph::net::commands::resume());
  else
    commands_->submit(CommandPurpose::pause, sph::net::commands::pause());
}

void ViewerSession::move_body(std::uint32_t id, const Eigen::Vector3f& position,
                              const Eigen::Vector3f& velocity) {
  if (sliders_.read_only()) return;
  net::commands::BodyMotion motion;
  motion.position = {position.x(), position.y(), position.z()};
  motion.velocity = {velocity.x(), velocity.y(), velocity.z()};
  waiting_move_ = net::commands::move_body(id, motion);
  send_waiting_move();
}

void ViewerSession::send_waiting_move() {
  if (!waiting_move_ || commands_->outstanding(CommandPurpose::move_body) > 0) return;
  commands_->submit(CommandPurpose::move_body, std::move(*waiting_move_));
  waiting_move_.reset();
}

}  // namespace sph::viewer
