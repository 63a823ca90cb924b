#include "replay.h"

#include <array>
#include <cmath>
#include <iterator>
#include <stdexcept>
#include <zmq_addon.hpp>

namespace sph::replay {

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

bool is_frame_topic(std::string_view t) {
  return t == net::kTopicParticles || t == net::kTopicParticlesSpeed;
}

}  // namespace

Replay::Replay(const rec::RecordingReader& recording, const ReplayOptions& options)
    : recording_(recording), options_(options), context_(1), speed_(options.speed) {
  if (!(speed_ > 0 && std::isfinite(speed_)))
    throw std::runtime_error("speed must be a positive number");
  if (auto problem = net::check_server_security(options.security,
                                                {options.pub_endpoint, options.cmd_endpoint}))
    throw std::runtime_error(*problem);
  security_ = std::make_unique<net::ServerSecurity>(context_, options.security);
  xpub_ = zmq::socket_t(context_, zmq::socket_type::xpub);
  xpub_.set(zmq::sockopt::linger, 0);
  xpub_.set(zmq::sockopt::sndhwm, 16);
  router_ = zmq::socket_t(context_, zmq::socket_type::router);
  router_.set(zmq::sockopt::linger, 0);
  router_.set(zmq::sockopt::maxmsgsize, std::int64_t{16} << 20);
  security_->configure_publish_socket(xpub_);
  security_->configure_command_socket(router_);
  pub_endpoint_ = bind_and_resolve(xpub_, options.pub_endpoint, "publish");
  cmd_endpoint_ = bind_and_resolve(router_, options.cmd_endpoint, "command");

  const auto& records = recording_.records();
  for (std::size_t i = 0; i < records.size(); ++i) {
    if (is_frame_topic(records[i].topic)) frame_records_.push_back(i);
    if (!have_state_ && records[i].topic == net::kTopicState)
      have_state_ = state_.ParseFromString(recording_.read(i));
  }
  if (frame_records_.empty())
    throw std::runtime_error(recording_.path().string() +
                             " holds no particle frame: nothing to replay");
}

Replay::~Replay() {
  xpub_.close();
  router_.close();
  security_.reset();
}

bool Replay::wanted(std::string_view topic) const {
  for (const std::string& s : subscriptions_)
    if (topic.starts_with(s)) return true;
  return false;
}

void Replay::send(std::string_view topic, const std::string& body) {
  std::array<zmq::message_t, 2> out{zmq::message_t(topic.data(), topic.size()),
                                    zmq::message_t(body.data(), body.size())};
  zmq::send_multipart(xpub_, out, zmq::send_flags::dontwait);
}

v1::State Replay::current_state() {
  v1::State s = have_state_ ? state_ : v1::State();
  s.set_protocol_version(net::kProtocolVersion);
  s.set_revision(revision_);
  s.set_paused(paused_);
  if (!have_state_) s.set_scene_name("recording");
  s.set_scene_name(s.scene_name() + " (replay)");
  if (have_frame_) {
    s.set_frame(frame_.frame());
    s.set_sim_time(frame_.sim_time());
    s.set_particle_count(frame_.particle_count());
    if (s.box_size_size() == 0)
      for (float b : frame_.box_size()) s.add_box_size(b);
  }
  // A replay serves the recorded float32 topics only: naming no compact format makes clients that
  // prefer compact frames (sph-viewer's default) ask for float32 ones.
  s.set_compact_format_version(0);
  s.set_may_steer(true);
  return s;
}

void Replay::publish_state() {
  ++revision_;
  send(net::kTopicState, current_state().SerializeAsString());
}

void Replay::publish_frame() {
  if (!have_frame_) return;
  frame_.set_revision(revision_);
  const bool has_speed = !frame_.speed().empty();
  if (has_speed && wanted(net::kTopicParticlesSpeed))
    send(net::kTopicParticlesSpeed, frame_.SerializeAsString());
  if (wanted(net::kTopicParticles)) {
    // The plain topic carries positions only: take the speed out for the copy on the wire.
    std::string speed;
    frame_.mutable_speed()->swap(speed);
    send(net::kTopicParticles, frame_.SerializeAsString());
    frame_.mutable_speed()->swap(speed);
  }
}

void Replay::emit(std::size_t index) {
  const rec::RecordInfo& r = recording_.records()[index];
  last_emitted_wall_ = r.wall_time;
  if (r.topic == net::kTopicState) {
    v1::State s;
    if (!s.ParseFromString(recording_.read(index))) return;
    state_ = std::move(s);
    have_state_ = true;
    publish_state();
  } else if (is_frame_topic(r.topic)) {
    v1::ParticleFrame f;
    if (!f.ParseFromString(recording_.read(index))) return;
    frame_ = std::move(f);
    have_frame_ = true;
    publish_frame();
  } else if (r.topic == net::kTopicMesh) {
    mesh_ = recording_.read(index);
    if (wanted(net::kTopicMesh)) send(net::kTopicMesh, mesh_);
  } else {
    if (wanted(r.topic)) send(r.topic, recording_.read(index));
  }
}

void Replay::rebase() {
  base_wall_ = Clock::now();
  base_rec_ = last_emitted_wall_;
}

void Replay::seek_to(std::size_t frame_pos) {
  const std::size_t target = frame_records_[frame_pos];
  const auto& records = recording_.records();
  // The state in effect there: the last one recorded before the frame.
  for (std::size_t i = target; i-- > 0;)
    if (records[i].topic == net::kTopicState) {
      v1::State s;
      if (s.ParseFromString(recording_.read(i))) {
        state_ = std::move(s);
        have_state_ = true;
      }
      break;
    }
  mesh_.clear();
  for (std::size_t i = target; i-- > 0;)
    if (records[i].topic == net::kTopicMesh) {
      mesh_ = recording_.read(i);
      break;
    }
  at_end_ = false;
  emit(target);
  publish_state();
  if (!mesh_.empty() && wanted(net::kTopicMesh)) send(net::kTopicMesh, mesh_);
  pos_ = target + 1;
  rebase();
}

std::optional<std::string> Replay::handle(const v1::Command& command, v1::ErrorCode& code) {
  const auto fail = [&](v1::ErrorCode c, std::string message) {
    code = c;
    return std::optional<std::string>(std::move(message));
  };
  const std::string live_only =
      " needs a live sph-server: this is a replay of " + recording_.path().filename().string();
  if (command.protocol_version() != net::kProtocolVersion)
    return fail(v1::VERSION_MISMATCH,
                "protocol version " + std::to_string(command.protocol_version()) +
                    ", this replay speaks " + std::to_string(net::kProtocolVersion));
  switch (command.kind_case()) {
    case v1::Command::kGetState:
      return std::nullopt;
    case v1::Command::kSet:
      return fail(v1::NOT_LIVE, "set (parameters)" + live_only);
    case v1::Command::kRestart:
      return fail(v1::NOT_LIVE, "restart" + live_only);
    case v1::Command::kLoadScene:
      return fail(v1::NOT_LIVE, "load_scene" + live_only);
    case v1::Command::kAddBody:
    case v1::Command::kRemoveBody:
    case v1::Command::kMoveBody:
      return fail(v1::NOT_LIVE, "add_body, remove_body and move_body" + live_only);
    case v1::Command::kPause:
      if (!paused_) {
        paused_ = true;
        publish_state();
      }
      return std::nullopt;
    case v1::Command::kResume:
      if (paused_) {
        paused_ = false;
        if (at_end_) seek_to(0);  // resuming at the end plays it again from the start
        rebase();
        publish_state();
      }
      return std::nullopt;
    case v1::Command::kStep: {
      if (!paused_) return fail(v1::BAD_STATE, "step: the replay is playing; pause it first");
      const std::uint32_t n = command.step().count();
      if (n < 1) return fail(v1::BAD_PARAMETER, "step: count must be at least 1");
      if (at_end_ || pos_ >= recording_.records().size())
        return fail(v1::BAD_STATE, "step: at the end of the recording (seek or resume)");
      std::uint32_t frames = 0;
      while (frames < n && pos_ < recording_.records().size()) {
        if (is_frame_topic(recording_.records()[pos_].topic)) ++frames;
        emit(pos_++);
      }
      if (pos_ >= recording_.records().size()) at_end_ = true;
      publish_state();
      rebase();
      return std::nullopt;
    }
    case v1::Command::kSeek: {
      const double t = command.seek().sim_time();
      if (!std::isfinite(t)) return fail(v1::BAD_PARAMETER, "seek: time is not a finite number");
      const auto& records = recording_.records();
      const double last = records[frame_records_.back()].sim_time;
      for (std::size_t k = 0; k < frame_records_.size(); ++k)
        if (records[frame_records_[k]].sim_time >= t) {
          seek_to(k);
          return std::nullopt;
        }
      return fail(v1::BAD_PARAMETER, "seek: t = " + std::to_string(t) +
                                         " s is beyond the recording's last frame at " +
                                         std::to_string(last) + " s");
    }
    case v1::Command::kSpeed: {
      const double x = command.speed().speed();
      if (!(x >= 0.01 && x <= 100))
        return fail(v1::BAD_PARAMETER, "speed: " + std::to_string(x) + " out of range [0.01, 100]");
      speed_ = x;
      rebase();
      return std::nullopt;
    }
    case v1::Command::KIND_NOT_SET:
      break;
  }
  return fail(v1::UNKNOWN_COMMAND,
              "unknown or empty command (a replay knows: get_state, pause, resume, step, seek, "
              "speed)");
}

void Replay::on_command() {
  for (int burst = 0; burst < 64; ++burst) {
    std::vector<zmq::message_t> parts;
    if (!zmq::recv_multipart(router_, std::back_inserter(parts), zmq::recv_flags::dontwait)) return;
    if (parts.size() < 2) continue;
    zmq::message_t body = std::move(parts.back());
    parts.pop_back();
    v1::Reply reply;
    reply.set_protocol_version(net::kProtocolVersion);
    v1::Command command;
    const bool may_steer = security_->may_steer(body);
    v1::ErrorCode code = v1::OK;
    std::optional<std::string> error;
    if (!command.ParseFromArray(body.data(), static_cast<int>(body.size()))) {
      code = v1::MALFORMED;
      error = "the " + std::to_string(body.size()) + " bytes received do not parse as a Command";
    } else if (!may_steer && command.kind_case() != v1::Command::kGetState) {
      code = v1::NOT_ALLOWED;
      error = "not allowed to steer: this client's key may only watch";
    } else {
      error = handle(command, code);
    }
    reply.set_request_id(command.request_id());
    reply.set_ok(!error);
    if (error) {
      reply.set_code(code);
      reply.set_error(*error);
    }
    *reply.mutable_state() = current_state();
    if (!may_steer) reply.mutable_state()->set_may_steer(false);
    parts.emplace_back(reply.SerializeAsString());
    zmq::send_multipart(router_, parts, zmq::send_flags::dontwait);
  }
}

void Replay::on_subscription() {
  bool added = false;
  for (int burst = 0; burst < 256; ++burst) {
    zmq::message_t event;
    if (!xpub_.recv(event, zmq::recv_flags::dontwait)) break;
    if (event.size() < 1) continue;
    const auto* bytes = static_cast<const char*>(event.data());
    std::string topic(bytes + 1, event.size() - 1);
    if (bytes[0] == 1) {
      subscriptions_.insert(std::move(topic));
      added = true;
    } else if (bytes[0] == 0) {
      subscriptions_.erase(topic);
    }
  }
  // A new subscriber sees the current frame at once, as a viewer joining a paused server does.
  if (added && paused_) next_idle_ = Clock::now();
}

void Replay::run(const std::atomic<bool>& stop) {
  const auto& records = recording_.records();
  pos_ = 0;
  paused_ = false;
  rebase();
  base_rec_ = records.front().wall_time;
  if (options_.start_paused) {
    // Up to and including the first particle frame, then paused there.
    while (pos_ <= frame_records_.front()) emit(pos_++);
    paused_ = true;
    publish_state();
  }
  std::array<zmq::pollitem_t, 2> items{
      {{router_.handle(), 0, ZMQ_POLLIN, 0}, {xpub_.handle(), 0, ZMQ_POLLIN, 0}}};
  const auto idle_period = std::chrono::duration_cast<Clock::duration>(
      std::chrono::duration<double>(1.0 / options_.idle_rate));
  next_idle_ = Clock::now();
  while (!stop.load(std::memory_order_relaxed)) {
    auto now = Clock::now();
    Clock::time_point wake = now + std::chrono::milliseconds(100);
    if (!paused_) {
      // Everything due now, at most a burst, so commands are never starved.
      int burst = 0;
      for (; burst < 64 && pos_ < records.size(); ++burst) {
        const auto due =
            base_wall_ + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(
                             (records[pos_].wall_time - base_rec_) / speed_));
        if (due > now) {
          wake = std::min(wake, due);
          break;
        }
        emit(pos_++);
      }
      if (burst == 64) wake = now;  // more is due: poll without waiting
      if (pos_ >= records.size()) {
        if (options_.loop) {
          seek_to(0);
        } else {
          paused_ = true;
          at_end_ = true;
          publish_state();
        }
      }
    } else {
      if (now >= next_idle_) {
        publish_frame();
        if (!mesh_.empty() && wanted(net::kTopicMesh)) send(net::kTopicMesh, mesh_);
        next_idle_ = now + idle_period;
      }
      wake = std::min(wake, next_idle_);
    }
    const auto left = std::chrono::ceil<std::chrono::milliseconds>(wake - Clock::now());
    zmq::poll(items.data(), items.size(), std::max(left, std::chrono::milliseconds(0)));
    if (items[1].revents & ZMQ_POLLIN) on_subscription();
    if (items[0].revents & ZMQ_POLLIN) on_command();
  }
}

}  // namespace sph::replay
