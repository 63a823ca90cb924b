#include "viewer_session.h"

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

ViewerSession::ViewerSession(SessionSettings settings)
    : settings_(std::move(settings)),
      context_(1),
      subscriber_(context_, settings_.pub_endpoint, 4, settings_.security) {
  // Subscribe first, then ask: no state change can fall between the two.
  resubscribe();
  commands_ = std::make_unique<CommandWorker>(context_, settings_.cmd_endpoint,
                                              settings_.command_timeout, settings_.security);
  ask_state();
}

ViewerSession::~ViewerSession() = default;

void ViewerSession::resubscribe() {
  subscriber_.set_topics(viewer_topics(draw_mode_, colour_by_speed_));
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
  // Heartbeat: a quiet server (paused, or gone) is asked for its state, one question at a time.
  const bool quiet = !last_heard_ || now - *last_heard_ >= settings_.heartbeat;
  if (quiet && now - last_asked_ >= settings_.heartbeat &&
      commands_->outstanding(CommandPurpose::get_state) == 0)
    ask_state();
}

void ViewerSession::take_published(Clock::time_point now) {
  auto latest = subscriber_.drain_latest();
  if (latest.empty()) return;
  const bool was_fresh = fresh_connection_;
  last_heard_ = now;

  // Right after switching colour on or off both particle topics may be queued: the one subscribed
  // to now wins, the other only fills in until it comes.
  const bool speeds = speeds_subscribed();
  const auto wanted = speeds ? net::kTopicParticlesSpeed : net::kTopicParticles;
  const auto other = speeds ? net::kTopicParticles : net::kTopicParticlesSpeed;
  auto it = latest.find(std::string(wanted));
  if (it == latest.end()) it = latest.find(std::string(other));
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
    }
  }
  if (auto m = latest.find(std::string(net::kTopicMesh)); m != latest.end() && mesh_visible()) {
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

void ViewerSession::take_state(const sph::v1::State& state, bool from_reply) {
  // The state topic of one server is in order, so a revision going backwards there means a new
  // server; a reply may be overtaken by a published state and is then simply stale. may_steer is
  // per client: the slider model takes it from replies only (StateSource).
  const bool backwards = sliders_.has_state() && state.revision() < sliders_.revision();
  const StateSource source = from_reply ? StateSource::reply : StateSource::published;
  if (fresh_connection_ && from_reply) {
    sliders_.reset_state(state, source);
    fresh_connection_ = false;
  } else if (backwards && !from_reply) {
    sliders_.reset_state(state, source);
  } else {
    sliders_.apply_state(state, source);
  }
}

void ViewerSession::take_replies(Clock::time_point now) {
  for (auto& done : commands_->take_finished()) {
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
  commands_->submit(CommandPurpose::set, sph::net::commands::set(request->parameter, request->value),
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

}  // namespace sph::viewer
