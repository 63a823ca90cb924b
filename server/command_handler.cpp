#include "command_handler.h"

#include <exception>
#include <new>
#include <string>

#include "reply.h"
#include "scene_loader.h"
#include "topics.h"
#include "wire_encode.h"

namespace sph::server {

v1::State make_state(const SimState& s) {
  v1::State out;
  out.set_protocol_version(net::kProtocolVersion);
  out.set_revision(s.revision);
  out.set_compact_format_version(net::kCompactFormatVersion);
  out.set_compact_mesh_format_version(net::kCompactMeshFormatVersion);
  out.set_paused(s.paused);
  out.set_scene_name(s.sim.scene().name);
  net::fill_parameters(s.sim.parameters(), s.in_effect, s.server, out);
  out.set_frame(s.sim.frame());
  out.set_sim_time(s.sim.time());
  out.set_particle_count(static_cast<std::uint32_t>(s.sim.particles().size()));
  for (int k = 0; k < 3; ++k) out.add_box_size(s.sim.scene().box_size[k]);
  out.set_may_steer(true);
  return out;
}

namespace {

using Failure = ReplyError;

std::optional<Failure> check_particle_limit(double count, const SimState& s) {
  if (count <= static_cast<double>(s.max_particles)) return std::nullopt;
  return Failure{v1::RESOURCE_LIMIT,
                 "particle_count = " + std::to_string(static_cast<long long>(count)) +
                     " is beyond this server's memory limit of " + std::to_string(s.max_particles) +
                     " particles (sph-server --max-particles)"};
}

std::optional<Failure> set_parameters(const v1::SetParameters& cmd, SimState& s) {
  Parameters next = s.sim.parameters();
  ServerParameters next_server = s.server;
  if (auto err = net::apply_values(cmd.values(), next, next_server))
    return Failure{v1::BAD_PARAMETER, *err};
  if (auto err = check_particle_limit(next.particle_count, s)) return err;
  s.sim.set_parameters(next);
  s.server = next_server;
  return std::nullopt;
}

std::optional<Failure> load_scene(const v1::LoadScene& cmd, SimState& s) {
  SceneDesc scene;
  // Server values the scene names replace the current ones; the others stay as they are.
  ServerParameters server = s.server;
  try {
    // Mesh files only from the server's scene folder (scene_loader.h, confined).
    if (!cmd.json().empty())
      scene = scene_from_json(cmd.json(), &server, s.scene_dir, /*confined=*/true);
    else if (cmd.has_scene())
      scene = scene_from_message(cmd.scene(), &server, s.scene_dir, /*confined=*/true);
    else
      return Failure{v1::BAD_SCENE, "load_scene: neither json nor scene given"};
  } catch (const SceneError& e) {
    return Failure{v1::BAD_SCENE, std::string("scene: ") + e.what()};
  }
  if (auto err = check_particle_limit(scene.params.particle_count, s)) return err;
  if (std::string err = validate_scene(scene); !err.empty())
    return Failure{v1::BAD_SCENE, "scene: " + err};
  // Build the new simulation aside and swap it in, so a failure leaves the old one running.
  Simulation next(scene);
  s.sim = std::move(next);
  s.in_effect = s.sim.parameters();
  s.server = server;
  ++s.generation;
  return std::nullopt;
}

std::optional<Failure> start_steps(const v1::StepN& cmd, SimState& s) {
  if (!s.paused) return Failure{v1::BAD_STATE, "step: the simulation is running; pause it first"};
  if (s.step_ticket)
    return Failure{v1::BAD_STATE, "step: an earlier step request is still running"};
  if (cmd.count() < 1 || cmd.count() > kMaxStepsPerRequest)
    return Failure{v1::BAD_PARAMETER, "step: count = " + std::to_string(cmd.count()) +
                                          " out of range [1, " +
                                          std::to_string(kMaxStepsPerRequest) + "]"};
  s.steps_remaining = cmd.count();
  return std::nullopt;
}

}  // namespace

CommandOutcome handle_command(const v1::Command& command, SimState& s) {
  CommandOutcome out;
  std::optional<Failure> failure;
  if (command.protocol_version() != net::kProtocolVersion) {
    failure = Failure{v1::VERSION_MISMATCH,
                      "protocol version " + std::to_string(command.protocol_version()) +
                          ", this server speaks " + std::to_string(net::kProtocolVersion)};
  } else {
    try {
      switch (command.kind_case()) {
        case v1::Command::kSet:
          failure = set_parameters(command.set(), s);
          out.changed = !failure;
          break;
        case v1::Command::kRestart:
          s.sim.restart();
          s.in_effect = s.sim.parameters();
          ++s.generation;
          out.changed = true;
          break;
        case v1::Command::kPause:
          out.changed = !s.paused;
          s.paused = true;
          break;
        case v1::Command::kResume:
          out.changed = s.paused;
          s.paused = false;
          break;
        case v1::Command::kStep:
          failure = start_steps(command.step(), s);
          out.deferred = !failure;
          break;
        case v1::Command::kLoadScene:
          failure = load_scene(command.load_scene(), s);
          out.changed = !failure;
          break;
        case v1::Command::kGetState:
          break;
        case v1::Command::kSeek:
        case v1::Command::kSpeed:
          failure = Failure{v1::NOT_LIVE,
                            "seek and speed need a recording: this is a live sph-server (replay a "
                            "recording with sph-replay, docs/recording.md)"};
          break;
        case v1::Command::KIND_NOT_SET:
          failure = Failure{v1::UNKNOWN_COMMAND,
                            "unknown or empty command (known: set, restart, pause, resume, step, "
                            "load_scene, get_state)"};
          break;
      }
    } catch (const std::bad_alloc&) {
      failure = Failure{v1::RESOURCE_LIMIT, "out of memory while applying the command"};
    } catch (const std::exception& e) {
      // The simulation refused what the checks let through: report it, change nothing.
      const bool scene = command.kind_case() == v1::Command::kLoadScene;
      failure = Failure{scene ? v1::BAD_SCENE : v1::BAD_PARAMETER, e.what()};
    }
  }
  if (out.changed) ++s.revision;
  out.reply = make_reply(command.request_id(), failure);
  if (!out.deferred) *out.reply.mutable_state() = make_state(s);
  return out;
}

}  // namespace sph::server
