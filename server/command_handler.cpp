#include "command_handler.h"

#include <cmath>
#include <exception>
#include <new>
#include <sstream>
#include <stdexcept>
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
  const std::vector<BodyState> bodies = s.sim.bodies();
  bool fresh = s.body_shapes_revision == s.revision && s.body_shapes.size() == bodies.size();
  for (std::size_t i = 0; fresh && i < bodies.size(); ++i)
    fresh = s.body_shapes[i].id() == bodies[i].id;
  if (!fresh) {
    s.body_shapes.resize(bodies.size());
    for (std::size_t i = 0; i < bodies.size(); ++i)
      net::fill_body_shape(bodies[i], s.body_shapes[i]);
    s.body_shapes_revision = s.revision;
  }
  for (std::size_t i = 0; i < bodies.size(); ++i) {
    v1::BodyShape& shape = *out.add_bodies();
    shape = s.body_shapes[i];
    net::fill_body_pose(bodies[i], *shape.mutable_pose());
  }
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

// --- Solid bodies (proto/sph.proto: AddBody, RemoveBody, MoveBody) -----------------------------

std::optional<Failure> add_body(const v1::AddBody& cmd, SimState& s, std::uint32_t& id) {
  if (!cmd.has_body()) return Failure{v1::BAD_SCENE, "add_body: no body given"};
  BodyDesc desc;
  try {
    // A mesh file only from the server's scene folder, as for a scene sent over the network.
    desc = body_from_message(cmd.body(), "add_body.body", s.scene_dir, /*confined=*/true);
  } catch (const SceneError& e) {
    return Failure{v1::BAD_SCENE, e.what()};
  }
  try {
    id = s.sim.add_body(desc);
  } catch (const std::invalid_argument& e) {
    return Failure{v1::BAD_SCENE, std::string("add_body.body: ") + e.what()};
  }
  return std::nullopt;
}

// The body `id`, or a failure naming the ids there are.
std::optional<Failure> find_body(const SimState& s, std::uint32_t id, const char* command,
                                 BodyState& out) {
  std::ostringstream ids;
  for (const BodyState& b : s.sim.bodies()) {
    if (b.id == id) {
      out = b;
      return std::nullopt;
    }
    ids << (ids.tellp() > 0 ? ", " : "") << b.id;
  }
  return Failure{v1::BAD_PARAMETER,
                 std::string(command) + ": no body with id " + std::to_string(id) +
                     " (bodies: " + (ids.tellp() > 0 ? ids.str() : std::string("none")) + ")"};
}

std::optional<Failure> remove_body(const v1::RemoveBody& cmd, SimState& s) {
  BodyState body;
  if (auto err = find_body(s, cmd.id(), "remove_body", body)) return err;
  try {
    s.sim.remove_body(cmd.id());
  } catch (const std::invalid_argument& e) {
    return Failure{v1::BAD_PARAMETER, std::string("remove_body: ") + e.what()};
  }
  return std::nullopt;
}

// A MoveBody vector: absent (false), or exactly `n` finite numbers.
std::optional<Failure> read_vector(const google::protobuf::RepeatedField<double>& values, int n,
                                   const char* field, float* out, bool& given) {
  given = !values.empty();
  if (!given) return std::nullopt;
  std::ostringstream text;
  for (int i = 0; i < values.size(); ++i) text << (i ? ", " : "[") << values[i];
  text << "]";
  if (values.size() != n)
    return Failure{v1::BAD_PARAMETER, std::string("move_body.") + field + ": expected " +
                                          std::to_string(n) + " numbers, got " +
                                          std::to_string(values.size()) + " " + text.str()};
  for (int i = 0; i < n; ++i) {
    if (!std::isfinite(values[i]))
      return Failure{v1::BAD_PARAMETER,
                     std::string("move_body.") + field + ": not a finite number in " + text.str()};
    out[i] = static_cast<float>(values[i]);
  }
  return std::nullopt;
}

std::optional<Failure> move_body(const v1::MoveBody& cmd, SimState& s) {
  Eigen::Vector3f position, velocity, angular;
  float q[4];
  bool has_position = false, has_orientation = false, has_velocity = false, has_angular = false;
  if (auto err = read_vector(cmd.position(), 3, "position", position.data(), has_position))
    return err;
  if (auto err = read_vector(cmd.orientation(), 4, "orientation", q, has_orientation)) return err;
  if (auto err = read_vector(cmd.velocity(), 3, "velocity", velocity.data(), has_velocity))
    return err;
  if (auto err =
          read_vector(cmd.angular_velocity(), 3, "angular_velocity", angular.data(), has_angular))
    return err;
  if (!has_position && !has_orientation && !has_velocity && !has_angular)
    return Failure{v1::BAD_PARAMETER,
                   "move_body: nothing to do (give position, orientation, velocity or "
                   "angular_velocity)"};
  Eigen::Quaternionf orientation(q[0], q[1], q[2], q[3]);
  if (has_orientation) {
    const float norm = orientation.norm();
    if (!(norm > 1e-6f) || !std::isfinite(norm))
      return Failure{v1::BAD_PARAMETER,
                     "move_body.orientation: a quaternion [w, x, y, z] of length > 0, got length " +
                         std::to_string(norm)};
    orientation.normalize();
  }
  BodyState body;
  if (auto err = find_body(s, cmd.id(), "move_body", body)) return err;
  const bool pose = has_position || has_orientation, motion = has_velocity || has_angular;
  // All or nothing: a velocity the simulation refuses takes back the pose just set.
  try {
    if (pose)
      s.sim.set_body_pose(cmd.id(), has_position ? position : body.position,
                          has_orientation ? orientation : body.orientation);
  } catch (const std::invalid_argument& e) {
    return Failure{v1::BAD_PARAMETER, "move_body: " + std::string(e.what())};
  }
  try {
    if (motion)
      s.sim.set_body_velocity(cmd.id(), has_velocity ? velocity : body.velocity,
                              has_angular ? angular : body.angular_velocity);
  } catch (const std::invalid_argument& e) {
    if (pose) s.sim.set_body_pose(cmd.id(), body.position, body.orientation);
    return Failure{v1::BAD_PARAMETER, "move_body: " + std::string(e.what())};
  }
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
  std::uint32_t body_id = 0;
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
        case v1::Command::kAddBody:
          failure = add_body(command.add_body(), s, body_id);
          out.changed = !failure;
          break;
        case v1::Command::kRemoveBody:
          failure = remove_body(command.remove_body(), s);
          out.changed = !failure;
          break;
        case v1::Command::kMoveBody:
          // Poses travel in the frames, at the publish rate: a move is no new revision (a drag
          // sends dozens a second, and each revision publishes a State with every shape).
          failure = move_body(command.move_body(), s);
          out.moved = !failure;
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
                            "load_scene, get_state, add_body, remove_body, move_body)"};
          break;
      }
    } catch (const std::bad_alloc&) {
      failure = Failure{v1::RESOURCE_LIMIT, "out of memory while applying the command"};
    } catch (const std::exception& e) {
      // The simulation refused what the checks let through: report it, change nothing.
      const bool scene = command.kind_case() == v1::Command::kLoadScene ||
                         command.kind_case() == v1::Command::kAddBody;
      failure = Failure{scene ? v1::BAD_SCENE : v1::BAD_PARAMETER, e.what()};
    }
  }
  if (out.changed) ++s.revision;
  out.reply = make_reply(command.request_id(), failure);
  if (body_id != 0) out.reply.set_body_id(body_id);
  if (!out.deferred) *out.reply.mutable_state() = make_state(s);
  return out;
}

}  // namespace sph::server
