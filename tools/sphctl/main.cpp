// sphctl: drives a running sph-server from the shell. CLI11 lives only in this file.
#include <CLI/CLI.hpp>
#include <array>
#include <chrono>
#include <cmath>
#include <fstream>
#include <iostream>
#include <map>
#include <sstream>

#include "client.h"
#include "codec.h"
#include "commands.h"
#include "security_cli.h"
#include "sphctl_print.h"
#include "sphctl_record.h"
#include "topics.h"

namespace {

// Exit codes, documented in --help.
constexpr int kExitOk = 0;
constexpr int kExitServerError = 1;
constexpr int kExitUsage = 2;
constexpr int kExitNoServer = 3;

struct UsageError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// name=value items: numbers (true/on, false/off for switches) go in `values`; a value that is
// not a number is kept by name in `named`, for a choice parameter (solver=dfsph) whose names only
// the server's State knows.
struct Assignments {
  std::map<std::string, double> values;
  std::map<std::string, std::string> named;
};

Assignments parse_assignments(const std::vector<std::string>& items) {
  Assignments out;
  for (const std::string& item : items) {
    const std::size_t eq = item.find('=');
    if (eq == std::string::npos || eq == 0)
      throw UsageError("set " + item + ": expected name=value");
    const std::string name = item.substr(0, eq), text = item.substr(eq + 1);
    if (text == "true" || text == "on") {
      out.values[name] = 1;
      continue;
    }
    if (text == "false" || text == "off") {
      out.values[name] = 0;
      continue;
    }
    std::size_t used = 0;
    double v = 0;
    try {
      v = std::stod(text, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used != 0 && used == text.size())
      out.values[name] = v;
    else
      out.named[name] = text;
  }
  return out;
}

// Maps the named values to their index in the parameter's choices, as the server's State lists
// them; a parameter without choices or a name not among them is a usage error.
void resolve_choices(const Assignments& in, const sph::v1::State& state,
                     std::map<std::string, double>& values) {
  for (const auto& [name, text] : in.named) {
    const sph::v1::ParameterState* p = sph::net::find_parameter(state, name);
    if (!p || p->choices().empty())
      throw UsageError("set " + name + "=" + text + ": '" + text + "' is not a number");
    std::string known;
    for (int i = 0; i < p->choices_size(); ++i) {
      if (p->choices(i) == text) {
        values[name] = i;
        known.clear();
        break;
      }
      known += (known.empty() ? "" : ", ") + p->choices(i);
    }
    if (!known.empty()) throw UsageError("set " + name + "=" + text + ": not one of " + known);
  }
}

std::string read_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw UsageError("load: cannot read " + path);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

// "x,y,z" (or n numbers): a usage error naming the option otherwise.
template <std::size_t N>
std::array<double, N> parse_numbers(const std::string& text, const std::string& option) {
  std::array<double, N> out{};
  std::size_t at = 0;
  for (std::size_t i = 0; i < N; ++i) {
    const std::size_t end = i + 1 < N ? text.find(',', at) : text.size();
    const std::string item = end == std::string::npos ? "" : text.substr(at, end - at);
    std::size_t used = 0;
    try {
      out[i] = std::stod(item, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (end == std::string::npos || used == 0 || used != item.size() || !std::isfinite(out[i]) ||
        (i + 1 == N && text.find(',', at) != std::string::npos))
      throw UsageError(option + ": expected " + std::to_string(N) +
                       " finite numbers separated by commas, got '" + text + "'");
    at = end + 1;
  }
  return out;
}

// What `sphctl body add` and `body move` read from the command line, as typed.
struct BodyOptions {
  std::string shape, kind = "static", at, velocity, angular_velocity, half_extents, file, axis,
                     orientation;
  double radius = 0, half_length = 0, density = 0, scale = 1, angle = 0;
  std::uint32_t id = 0;
  bool json = false;
};

sph::v1::Body body_from_options(const BodyOptions& o, const CLI::App& add) {
  sph::v1::Body body;
  body.set_shape(o.shape);
  body.set_kind(o.kind);
  const auto put = [](const auto& values, google::protobuf::RepeatedField<double>* out) {
    for (double v : values) out->Add(v);
  };
  put(parse_numbers<3>(o.at, "--at"), body.mutable_position());
  // Each shape's own sizes and none of another's (the server checks again, naming the field).
  const auto given = [&](const char* option) { return add.count(option) > 0; };
  const auto needs = [&](const char* option, bool wanted) {
    if (wanted && !given(option))
      throw UsageError("body add " + o.shape + ": " + option + " is required");
    if (!wanted && given(option))
      throw UsageError("body add " + o.shape + ": a " + o.shape + " has no " + option);
  };
  needs("--half-extents", o.shape == "box");
  needs("--radius", o.shape == "sphere" || o.shape == "capsule");
  needs("--half-length", o.shape == "capsule");
  needs("--file", o.shape == "mesh");
  if (given("--half-extents"))
    put(parse_numbers<3>(o.half_extents, "--half-extents"), body.mutable_half_extents());
  if (given("--radius")) body.set_radius(o.radius);
  if (given("--half-length")) body.set_half_length(o.half_length);
  if (given("--file")) body.set_mesh(o.file);
  if (given("--density")) body.set_density(o.density);
  if (given("--scale")) body.set_scale(o.scale);
  if (given("--axis")) put(parse_numbers<3>(o.axis, "--axis"), body.mutable_axis());
  if (given("--angle")) body.set_angle_degrees(o.angle);
  if (given("--velocity")) put(parse_numbers<3>(o.velocity, "--velocity"), body.mutable_velocity());
  if (given("--angular-velocity"))
    put(parse_numbers<3>(o.angular_velocity, "--angular-velocity"),
        body.mutable_angular_velocity());
  return body;
}

sph::net::commands::BodyMotion motion_from_options(const BodyOptions& o, const CLI::App& move) {
  sph::net::commands::BodyMotion m;
  if (move.count("--at")) m.position = parse_numbers<3>(o.at, "--at");
  if (move.count("--orientation")) m.orientation = parse_numbers<4>(o.orientation, "--orientation");
  if (move.count("--velocity")) m.velocity = parse_numbers<3>(o.velocity, "--velocity");
  if (move.count("--angular-velocity"))
    m.angular_velocity = parse_numbers<3>(o.angular_velocity, "--angular-velocity");
  if (!m.position && !m.orientation && !m.velocity && !m.angular_velocity)
    throw UsageError(
        "body move: give at least one of --at, --orientation, --velocity, --angular-velocity");
  return m;
}

int report(const sph::net::CommandResult& r, bool json, bool print_state) {
  if (r.status == sph::net::CommandStatus::no_server) {
    std::cerr << "sphctl: " << r.error << "\n";
    return kExitNoServer;
  }
  if (!r.ok()) {
    std::cerr << "sphctl: server refused (" << sph::v1::ErrorCode_Name(r.code) << "): " << r.error
              << "\n";
    return kExitServerError;
  }
  if (print_state)
    std::cout << (json ? sphctl::to_json(r.state) + "\n" : sphctl::state_text(r.state));
  return kExitOk;
}

struct WatchOptions {
  int frames = 0;  // 0: until interrupted
  bool json = false;
  bool mesh = false;
  bool speed = false;
  bool state = false;
  int compact_every = 0;  // 0: float32 frames; N: compact frames, every Nth
};

int watch(zmq::context_t& ctx, const std::string& pub, double timeout_s, const WatchOptions& o,
          const sph::net::ClientSecurity& security) {
  sph::net::Subscriber sub(ctx, pub, 16, security);
  // With --mesh only mesh frames are watched (and counted); otherwise particle frames.
  const std::string counted =
      o.mesh ? std::string(sph::net::kTopicMesh)
      : o.compact_every > 0
          ? sph::net::compact_topic(o.speed, o.compact_every)
          : std::string(o.speed ? sph::net::kTopicParticlesSpeed : sph::net::kTopicParticles);
  sub.subscribe(counted);
  if (o.state) sub.subscribe(sph::net::kTopicState);
  const auto timeout = std::chrono::milliseconds(static_cast<long>(timeout_s * 1000));
  int seen = 0;
  while (o.frames == 0 || seen < o.frames) {
    auto msg = sub.poll(timeout);
    if (!msg) {
      std::cerr << "sphctl: no " << counted << " message from " << pub << " within " << timeout_s
                << " s (is sph-server running there?)\n";
      return kExitNoServer;
    }
    std::cout << sphctl::frame_line(*msg, msg->bytes, o.json) << std::endl;
    if (msg->topic == counted) ++seen;
  }
  return kExitOk;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "sphctl: command client for sph-server.\n"
      "Exit codes: 0 ok, 1 the server refused the command (its error is printed), 2 usage error, "
      "3 no server (no reply or no frames within --timeout)."};
  app.require_subcommand(1);
  std::string cmd_ep{sph::net::kDefaultCmdEndpoint}, pub_ep{sph::net::kDefaultPubEndpoint};
  // Commands other than get are applied between two steps: a large scene's step takes seconds.
  double timeout_s = 10.0;
  app.add_option("--cmd", cmd_ep, "command endpoint of the server")->capture_default_str();
  app.add_option("--pub", pub_ep, "publish endpoint of the server (watch)")->capture_default_str();
  app.add_option("--timeout", timeout_s, "seconds to wait for a reply or a frame")
      ->check(CLI::Range(0.01, 3600.0))
      ->capture_default_str();

  sph::net::ClientSecurityOptions security_options;
  sph::net::add_client_security_options(app, security_options);
  sph::net::KeygenOptions keygen_options;
  auto* keygen = sph::net::add_keygen_command(app, keygen_options);

  bool json = false;
  auto* get = app.add_subcommand("get", "print the server's state (parameters, revision, ...)");
  get->add_flag("--json", json, "print the State message as JSON (protobuf JSON mapping)");

  std::vector<std::string> assignments;
  auto* set = app.add_subcommand("set", "set parameters, all at once or none: name=value ...");
  set->add_option("assignments", assignments, "name=value (true/false/on/off for switches)")
      ->required();
  set->add_flag("--json", json, "print the new state as JSON");

  auto* restart = app.add_subcommand("restart", "rebuild the scene with the current parameters");
  auto* pause = app.add_subcommand("pause", "stop stepping (frames keep coming)");
  auto* resume = app.add_subcommand("resume", "start stepping again");
  std::uint32_t steps = 0;
  auto* step = app.add_subcommand("step", "take N steps while paused; returns when they are done");
  step->add_option("N", steps, "number of steps")->required()->check(CLI::PositiveNumber);
  std::string scene_file;
  auto* load = app.add_subcommand("load", "load a scene file (JSON) into the server");
  load->add_option("FILE", scene_file, "scene file")->required();

  WatchOptions wo;
  auto* watch_cmd = app.add_subcommand("watch", "print published frames as they arrive");
  watch_cmd->add_option("--frames", wo.frames, "stop after N frames (0: never)")
      ->check(CLI::NonNegativeNumber);
  watch_cmd->add_flag("--json", wo.json, "one JSON object per frame");
  watch_cmd->add_flag("--mesh", wo.mesh, "watch surface mesh frames (vertex, triangle counts)");
  watch_cmd->add_flag("--speed", wo.speed, "watch frames carrying per-particle speed");
  watch_cmd->add_flag("--state", wo.state, "also print state changes");
  watch_cmd
      ->add_option("--compact", wo.compact_every,
                   "watch compact particle frames, every Nth published one (1, 2, 4, 8)")
      ->check(CLI::IsMember({1, 2, 4, 8}));

  sphctl::RecordOptions ro;
  double record_limit_mb = 0;
  auto* record_cmd = app.add_subcommand(
      "record",
      "write what the server publishes to FILE (docs/recording.md) until --seconds "
      "pass or SIGINT");
  record_cmd->add_option("FILE", ro.file, "recording to write")->required();
  record_cmd->add_option("--seconds", ro.seconds, "stop after this long (0: on SIGINT)")
      ->check(CLI::NonNegativeNumber);
  record_cmd->add_flag("--mesh", ro.mesh,
                       "record surface meshes too (the server then builds them)");
  record_cmd->add_option("--zstd", ro.writer.zstd_level, "zstd level for the messages (0: off)")
      ->check(CLI::Range(0, 19));
  record_cmd->add_option("--limit", record_limit_mb, "end before the file passes this many MB")
      ->check(CLI::NonNegativeNumber);

  double seek_time = 0, speed = 1;
  auto* seek = app.add_subcommand("seek", "replay only (sph-replay): jump to simulated time T");
  seek->add_option("T", seek_time, "simulated time, s")->required();
  auto* speed_cmd = app.add_subcommand("speed", "replay only (sph-replay): playback speed X");
  speed_cmd->add_option("X", speed, "1: as recorded, 2: twice as fast")->required();

  BodyOptions bo;
  auto* body = app.add_subcommand(
      "body", "solid bodies in the water: add, move, list, remove (ids as `body list` shows them)");
  body->require_subcommand(1);
  auto* body_add = body->add_subcommand(
      "add", "add a body; prints its id. Sizes before --scale, in m; positions in the box frame");
  body_add->add_option("SHAPE", bo.shape, "box, sphere, capsule or mesh")
      ->required()
      ->check(CLI::IsMember({"box", "sphere", "capsule", "mesh"}));
  body_add->add_option("--at", bo.at, "x,y,z of its centre, m")->required();
  body_add->add_option("--kind", bo.kind, "static, kinematic (moved by commands) or dynamic")
      ->check(CLI::IsMember({"static", "kinematic", "dynamic"}))
      ->capture_default_str();
  body_add->add_option("--radius", bo.radius, "sphere, capsule: radius, m");
  body_add->add_option("--half-extents", bo.half_extents, "box: hx,hy,hz, m");
  body_add->add_option("--half-length", bo.half_length,
                       "capsule: half the length of its segment along its y axis, m");
  body_add->add_option("--file", bo.file,
                       "mesh: an .obj or .stl file inside the server's scene folder, by a "
                       "relative path (as a scene names it)");
  body_add->add_option("--density", bo.density, "kg/m^3 (dynamic bodies)");
  body_add->add_option("--scale", bo.scale, "uniform scale of the shape");
  body_add->add_option("--axis", bo.axis, "orientation: rotation axis x,y,z (with --angle)");
  body_add->add_option("--angle", bo.angle, "orientation: angle about --axis, degrees");
  body_add->add_option("--velocity", bo.velocity, "kinematic: vx,vy,vz, m/s");
  body_add->add_option("--angular-velocity", bo.angular_velocity, "kinematic: wx,wy,wz, rad/s");
  auto* body_move = body->add_subcommand(
      "move", "set a kinematic or dynamic body's pose and/or velocity (what is left out stays)");
  body_move->add_option("ID", bo.id, "the body's id")->required();
  body_move->add_option("--at", bo.at, "x,y,z of its centre, m, box frame");
  body_move->add_option("--orientation", bo.orientation,
                        "w,x,y,z: quaternion, box frame from body frame");
  body_move->add_option("--velocity", bo.velocity, "vx,vy,vz, m/s");
  body_move->add_option("--angular-velocity", bo.angular_velocity, "wx,wy,wz, rad/s");
  auto* body_list = body->add_subcommand("list", "print the bodies: id, shape, kind, pose, sizes");
  body_list->add_flag("--json", bo.json, "print them as a JSON array (meshes without triangles)");
  auto* body_remove = body->add_subcommand("remove", "take a body out of the water");
  body_remove->add_option("ID", bo.id, "the body's id")->required();

  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    app.exit(e);
    return kExitUsage;
  }

  if (*keygen) return sph::net::run_keygen(keygen_options, std::cout, std::cerr);

  try {
    const sph::net::ClientSecurity security(security_options);
    zmq::context_t ctx(1);
    if (*watch_cmd) return watch(ctx, pub_ep, timeout_s, wo, security);
    if (*record_cmd) {
      ro.writer.size_limit = static_cast<std::uint64_t>(record_limit_mb * 1e6);
      return sphctl::record(ctx, pub_ep, cmd_ep, timeout_s, ro, security);
    }
    const auto timeout = std::chrono::milliseconds(static_cast<long>(timeout_s * 1000));
    sph::net::CommandClient client(ctx, cmd_ep, timeout, security);
    if (*get) return report(client.get_state(), json, true);
    if (*set) {
      const Assignments parsed = parse_assignments(assignments);
      std::map<std::string, double> values = parsed.values;
      if (!parsed.named.empty()) {
        const sph::net::CommandResult state = client.get_state();
        if (!state.ok()) return report(state, json, json);
        resolve_choices(parsed, state.state, values);
      }
      return report(client.set(values), json, json);
    }
    if (*restart) return report(client.restart(), false, false);
    if (*pause) return report(client.pause(), false, false);
    if (*resume) return report(client.resume(), false, false);
    if (*step) return report(client.step(steps), false, false);
    if (*load) return report(client.load_scene_json(read_file(scene_file)), false, false);
    if (*body_add) {
      const auto r = client.add_body(body_from_options(bo, *body_add));
      if (r.ok()) std::cout << r.body_id << "\n";
      return report(r, false, false);
    }
    if (*body_move)
      return report(
          client.send(sph::net::commands::move_body(bo.id, motion_from_options(bo, *body_move))),
          false, false);
    if (*body_remove) return report(client.remove_body(bo.id), false, false);
    if (*body_list) {
      const auto r = client.get_state();
      if (r.ok())
        std::cout << (bo.json ? sphctl::bodies_json(r.state) + "\n" : sphctl::bodies_text(r.state));
      return report(r, false, false);
    }
    if (*seek) return report(client.send(sph::net::commands::seek(seek_time)), false, false);
    if (*speed_cmd) return report(client.send(sph::net::commands::speed(speed)), false, false);
  } catch (const sph::net::KeyError& e) {
    std::cerr << "sphctl: " << e.what() << "\n";
    return kExitUsage;
  } catch (const UsageError& e) {
    std::cerr << "sphctl: " << e.what() << "\n";
    return kExitUsage;
  } catch (const zmq::error_t& e) {
    std::cerr << "sphctl: " << e.what() << " (check the endpoint)\n";
    return kExitUsage;
  }
  return kExitUsage;
}
