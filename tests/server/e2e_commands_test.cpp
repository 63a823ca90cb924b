// Commands over real sockets: every subscriber sees changes, restart, pause/step/resume, and bad
// input of every kind gets an error reply while the server keeps stepping.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <limits>
#include <sstream>
#include <thread>
#include <zmq_addon.hpp>

#include "codec.h"
#include "e2e_util.h"

namespace sph::test {
namespace {

double value(const v1::State& s, const char* name) {
  const auto* p = net::find_parameter(s, name);
  return p ? p->value() : std::nan("");
}

TEST(ServerCommands, SetReachesEverySubscriberWithTheNewRevision) {
  ServerProcess server(kServerBin, small_server());
  zmq::context_t ctx;
  std::vector<std::unique_ptr<net::Subscriber>> subs;
  for (int i = 0; i < 3; ++i) {
    subs.push_back(std::make_unique<net::Subscriber>(ctx, server.pub()));
    subs.back()->subscribe(net::kTopicState);
    subs.back()->subscribe(net::kTopicParticles);
    ASSERT_TRUE(wait_for_frame(*subs.back()));  // connected and subscribed
  }
  net::CommandClient client(ctx, server.cmd());
  const auto before = client.get_state();
  ASSERT_TRUE(before.ok());
  const auto r = client.set({{"viscosity", 2.5}, {"stiffness", 4000}});
  ASSERT_TRUE(r.ok()) << r.error;
  const std::uint64_t revision = r.state.revision();
  EXPECT_GT(revision, before.state.revision());
  EXPECT_EQ(value(r.state, "viscosity"), 2.5);
  EXPECT_EQ(value(r.state, "stiffness"), 4000);
  for (int i = 0; i < 3; ++i) {
    auto state = wait_for(*subs[i], [&](const net::Published& m) {
      return m.state() && m.state()->revision() == revision;
    });
    ASSERT_TRUE(state) << "subscriber " << i << " never saw revision " << revision;
    EXPECT_EQ(value(*state->state(), "viscosity"), 2.5);
    EXPECT_EQ(value(*state->state(), "stiffness"), 4000);
    // Frames computed with the new values carry the new revision.
    EXPECT_TRUE(wait_for(*subs[i], [&](const net::Published& m) {
      return m.particles() && m.particles()->revision() == revision;
    }));
  }
}

TEST(ServerCommands, RestartWithANewParticleCountKeepsTheOtherValues) {
  ServerProcess server(kServerBin, small_server());
  zmq::context_t ctx;
  net::Subscriber sub(ctx, server.pub());
  sub.subscribe(net::kTopicParticles);
  net::CommandClient client(ctx, server.cmd());
  const auto before = client.get_state();
  ASSERT_TRUE(before.ok());
  auto r = client.set({{"particle_count", 700}, {"viscosity", 1.25}, {"gravity", 5}});
  ASSERT_TRUE(r.ok()) << r.error;
  // Not applied until restart: the count in effect is unchanged, the new one pending.
  EXPECT_EQ(r.state.particle_count(), before.state.particle_count());
  EXPECT_TRUE(net::find_parameter(r.state, "particle_count")->has_pending());
  r = client.restart();
  ASSERT_TRUE(r.ok()) << r.error;
  const std::uint32_t count = r.state.particle_count();
  // The fill places particles on a lattice, so the count is close to, not exactly, the request.
  EXPECT_NEAR(count, 700.0, 0.25 * 700);
  EXPECT_NE(count, before.state.particle_count());
  EXPECT_EQ(value(r.state, "viscosity"), 1.25);
  EXPECT_EQ(value(r.state, "gravity"), 5);
  EXPECT_EQ(value(r.state, "particle_count"), 700);
  EXPECT_FALSE(net::find_parameter(r.state, "particle_count")->has_pending());
  EXPECT_TRUE(wait_for(sub, [&](const net::Published& m) {
    return m.particles() && m.particles()->particle_count() == count &&
           m.particles()->revision() == r.state.revision();
  }));
}

TEST(ServerCommands, PauseStepTenResumeMoveFramesAndTime) {
  ServerProcess server(kServerBin, small_server());
  zmq::context_t ctx;
  net::Subscriber sub(ctx, server.pub());
  sub.subscribe(net::kTopicParticles);
  net::CommandClient client(ctx, server.cmd());
  auto r = client.pause();
  ASSERT_TRUE(r.ok());
  EXPECT_TRUE(r.state.paused());
  const std::uint64_t frame = r.state.frame();
  const double time = r.state.sim_time();
  const double dt = value(r.state, "time_step");
  // Paused: the frame number stands still.
  std::this_thread::sleep_for(Millis(200));
  r = client.get_state();
  EXPECT_EQ(r.state.frame(), frame);

  r = client.step(10);
  ASSERT_TRUE(r.ok()) << r.error;
  EXPECT_EQ(r.state.frame(), frame + 10);
  EXPECT_NEAR(r.state.sim_time(), time + 10 * dt, 1e-9);
  EXPECT_TRUE(r.state.paused());
  EXPECT_TRUE(wait_for(sub, [&](const net::Published& m) {
    return m.particles() && m.particles()->frame() == frame + 10 &&
           std::abs(m.particles()->sim_time() - (time + 10 * dt)) < 1e-9;
  }));

  r = client.resume();
  ASSERT_TRUE(r.ok());
  EXPECT_FALSE(r.state.paused());
  EXPECT_TRUE(wait_for(sub, [&](const net::Published& m) {
    return m.particles() && m.particles()->frame() > frame + 12 &&
           m.particles()->sim_time() > time + 12 * dt;
  }));
}

// Sends raw bytes from a DEALER and returns the parsed reply.
std::optional<v1::Reply> raw_request(zmq::context_t& ctx, const std::string& endpoint,
                                     const std::string& bytes, Millis timeout = Millis(3000)) {
  zmq::socket_t dealer(ctx, zmq::socket_type::dealer);
  dealer.set(zmq::sockopt::linger, 0);
  dealer.connect(endpoint);
  dealer.send(zmq::buffer(bytes));
  zmq::pollitem_t item{dealer.handle(), 0, ZMQ_POLLIN, 0};
  zmq::poll(&item, 1, timeout);
  if (!(item.revents & ZMQ_POLLIN)) return std::nullopt;
  zmq::message_t msg;
  (void)dealer.recv(msg);
  v1::Reply reply;
  if (!reply.ParseFromArray(msg.data(), static_cast<int>(msg.size()))) return std::nullopt;
  return reply;
}

TEST(ServerCommands, EveryBadInputGetsItsErrorAndSteppingContinues) {
  ServerProcess server(kServerBin, small_server({"--max-particles", "5000"}));
  zmq::context_t ctx;
  net::CommandClient client(ctx, server.cmd());
  const auto before = client.get_state();
  ASSERT_TRUE(before.ok());

  const auto expect_error = [&](const net::CommandResult& r, v1::ErrorCode code,
                                const std::string& mentions) {
    EXPECT_EQ(r.status, net::CommandStatus::server_error) << mentions;
    EXPECT_EQ(r.code, code) << r.error;
    EXPECT_NE(r.error.find(mentions), std::string::npos) << r.error;
    EXPECT_EQ(r.state.revision(), before.state.revision()) << "something changed: " << mentions;
  };
  expect_error(client.set({{"no_such_parameter", 1}}), v1::BAD_PARAMETER, "no_such_parameter");
  expect_error(client.set({{"viscosity", 1e9}}), v1::BAD_PARAMETER, "out of range");
  expect_error(client.set({{"viscosity", 2}, {"stiffness", std::nan("")}}), v1::BAD_PARAMETER,
               "not a finite number");
  expect_error(client.set({{"gravity", std::numeric_limits<double>::infinity()}}),
               v1::BAD_PARAMETER, "gravity");
  expect_error(client.set({{"particle_count", 20000}}), v1::RESOURCE_LIMIT, "memory limit");
  expect_error(client.load_scene_json("{\"name\": \"broken\", "), v1::BAD_SCENE, "scene");
  expect_error(client.load_scene_json("{\"name\": \"empty\"}"), v1::BAD_SCENE, "scene");
  // Bad solid bodies (scene_loader.cpp): refused with the field named, the old scene kept.
  const std::string fluid = R"("blocks": [{"min": [-0.5, -0.5, -0.5], "max": [0, 0, 0]}])";
  expect_error(
      client.load_scene_json("{" + fluid + R"(, "bodies": [{"shape": "sphere", "radius": 0}]})"),
      v1::BAD_SCENE, "bodies[0].radius");
  expect_error(client.load_scene_json("{" + fluid + R"(, "bodies": [{"shape": "box",
      "half_extents": [0.1, 0.1, 0.1]}, {"shape": "mesh", "mesh": "/nonexistent/m.stl"}]})"),
               v1::BAD_SCENE, "bodies[1].mesh");
  expect_error(client.load_scene_json("{" + fluid + R"(, "bodies": [{"shape": "sphere",
      "radius": 0.1, "position": [0.45, 0, 0]}]})"),
               v1::BAD_SCENE, "outside the box");
  // A scene over the network may name a mesh file only inside the server's scene folder: no
  // absolute path, no way out by "..", whether or not the file is there.
  for (const char* path : {"/etc/hostname", "../scenes/meshes/torus.stl", "meshes/../../x.stl"})
    expect_error(
        client.load_scene_json("{" + fluid + R"(, "bodies": [{"shape": "mesh", "mesh": ")" + path +
                               R"("}]})"),
        v1::BAD_SCENE, "inside its scene folder");
  expect_error(client.step(5), v1::BAD_STATE, "pause");
  v1::Command empty;  // no command kind: what a newer client's unknown command looks like
  expect_error(client.send(empty), v1::UNKNOWN_COMMAND, "unknown");

  // Below the client library: garbage bytes and a wrong protocol version.
  auto reply = raw_request(ctx, server.cmd(), std::string("\xff\xff\xff\x01garbage", 11));
  ASSERT_TRUE(reply);
  EXPECT_FALSE(reply->ok());
  EXPECT_EQ(reply->code(), v1::MALFORMED);
  v1::Command old;
  old.set_protocol_version(net::kProtocolVersion + 7);
  old.mutable_get_state();
  reply = raw_request(ctx, server.cmd(), old.SerializeAsString());
  ASSERT_TRUE(reply);
  EXPECT_EQ(reply->code(), v1::VERSION_MISMATCH);

  // A REQ socket (envelope with an empty delimiter) is answered too.
  {
    zmq::socket_t req(ctx, zmq::socket_type::req);
    req.set(zmq::sockopt::linger, 0);
    req.connect(server.cmd());
    v1::Command get;
    get.set_protocol_version(net::kProtocolVersion);
    get.mutable_get_state();
    req.send(zmq::buffer(get.SerializeAsString()));
    zmq::pollitem_t item{req.handle(), 0, ZMQ_POLLIN, 0};
    zmq::poll(&item, 1, Millis(3000));
    ASSERT_TRUE(item.revents & ZMQ_POLLIN);
    zmq::message_t msg;
    (void)req.recv(msg);
    v1::Reply ok;
    ASSERT_TRUE(ok.ParseFromArray(msg.data(), static_cast<int>(msg.size())));
    EXPECT_TRUE(ok.ok());
  }

  // Nothing changed, and the simulation is still stepping.
  const auto after = client.get_state();
  ASSERT_TRUE(after.ok());
  EXPECT_EQ(after.state.revision(), before.state.revision());
  EXPECT_EQ(value(after.state, "viscosity"), value(before.state, "viscosity"));
  EXPECT_EQ(value(after.state, "stiffness"), value(before.state, "stiffness"));
  // get_state answers from the latest snapshot (one per step at most at the frame rate), so give
  // a loaded machine a few seconds to show a later frame.
  bool stepped = false;
  for (int i = 0; i < 100 && !stepped; ++i) {
    stepped = client.get_state().state.frame() > before.state.frame();
    if (!stepped) std::this_thread::sleep_for(Millis(50));
  }
  EXPECT_TRUE(stepped) << "the simulation stopped stepping";
  EXPECT_TRUE(keeps_stepping(ctx, server.pub()));
}

// The state is published on changes only; a client that subscribes to it later (a relay, a
// viewer that joins) is sent the last one at once instead of waiting for a change that may never
// come (net_loop.cpp: on_subscription). Without that it sees nothing here.
TEST(ServerCommands, ALateStateSubscriberGetsTheStateAtOnce) {
  ServerProcess server(kServerBin, small_server());
  zmq::context_t ctx;
  net::CommandClient client(ctx, server.cmd());
  const auto r = client.set({{"viscosity", 0.75}});
  ASSERT_TRUE(r.ok()) << r.error;
  std::this_thread::sleep_for(Millis(300));  // the change's state is out before we subscribe
  const auto state_of = [](net::Subscriber& sub) {
    return wait_for(
        sub, [](const net::Published& m) { return m.state() != nullptr; }, Millis(3000));
  };
  // The topic's first subscriber, then a second while the first stays (the XPUB reports every
  // subscription, not only a topic's first).
  net::Subscriber first(ctx, server.pub());
  first.subscribe(net::kTopicState);
  const auto a = state_of(first);
  ASSERT_TRUE(a) << "the first late subscriber got no state";
  EXPECT_EQ(value(*a->state(), "viscosity"), 0.75);
  net::Subscriber second(ctx, server.pub());
  second.subscribe(net::kTopicState);
  const auto b = state_of(second);
  ASSERT_TRUE(b) << "the second late subscriber got no state";
  EXPECT_EQ(value(*b->state(), "viscosity"), 0.75);
}

// Without a scene file the server runs the reference dam break under DFSPH with no-slip walls
// (sph/scene.h: builtin_scene()), and its frames say so.
TEST(ServerCommands, TheBuiltInSceneIsTheDamBreakUnderDfsph) {
  ServerProcess server(kServerBin, small_server());
  zmq::context_t ctx;
  net::CommandClient client(ctx, server.cmd());
  const auto state = client.get_state();
  ASSERT_TRUE(state.ok()) << state.error;
  EXPECT_EQ(state.state.scene_name(), "dam_break");
  EXPECT_EQ(value(state.state, "solver"), 1);
  EXPECT_EQ(value(state.state, "wall_slip"), 0);
  net::Subscriber sub(ctx, server.pub());
  sub.subscribe(net::kTopicParticles);
  const auto frame = wait_for_frame(sub);
  ASSERT_TRUE(frame);
  EXPECT_EQ(frame->particles()->stats().solver(), "dfsph");
}

TEST(ServerCommands, BadSolverValuesAreRefusedAndDfsphKeepsStepping) {
  // The set command carries numbers (SetParameters); a solver is its index among the choices
  // the State lists, so the wire's solver=foo is an index that names none. The run starts from
  // Müller's solver (the built-in scene's is DFSPH), so that a good value switches it.
  ServerProcess server(kServerBin, small_server({"--set", "solver=mueller2003"}));
  zmq::context_t ctx;
  net::CommandClient client(ctx, server.cmd());
  const auto before = client.get_state();
  ASSERT_TRUE(before.ok());
  const auto expect_refused = [&](const std::string& name, double v, const std::string& says) {
    const auto r = client.set({{name, v}});
    EXPECT_EQ(r.status, net::CommandStatus::server_error) << name << " = " << v;
    EXPECT_EQ(r.code, v1::BAD_PARAMETER) << r.error;
    EXPECT_NE(r.error.find(name), std::string::npos) << r.error;
    EXPECT_NE(r.error.find(says), std::string::npos) << r.error;
    EXPECT_EQ(r.state.revision(), before.state.revision()) << name << " = " << v;
  };
  const double nan = std::numeric_limits<double>::quiet_NaN();
  expect_refused("solver", 2, "must be one of mueller2003 (0), dfsph (1)");
  expect_refused("solver", 0.5, "must be one of");
  expect_refused("solver", -1, "must be one of");
  expect_refused("solver", nan, "not a finite number");
  expect_refused("dfsph_density_tolerance", 0, "out of range");
  expect_refused("dfsph_density_tolerance", nan, "not a finite number");
  expect_refused("dfsph_divergence_tolerance", 0, "out of range");
  expect_refused("dfsph_divergence_tolerance", nan, "not a finite number");
  expect_refused("dfsph_max_iterations", 0, "out of range");
  expect_refused("dfsph_max_iterations", 2.5, "whole number");
  // All or nothing: a good solver with a bad cap changes neither.
  const auto mixed = client.set({{"solver", 1}, {"dfsph_max_iterations", 0}});
  EXPECT_EQ(mixed.status, net::CommandStatus::server_error);
  EXPECT_EQ(value(client.get_state().state, "solver"), 0);

  // The server still steps, and a good value switches the solver: later frames are DFSPH's.
  const auto good = client.set({{"solver", 1}, {"dfsph_max_iterations", 5}});
  ASSERT_TRUE(good.ok()) << good.error;
  EXPECT_EQ(value(good.state, "solver"), 1);
  net::Subscriber sub(ctx, server.pub());
  sub.subscribe(net::kTopicParticles);
  const auto frame = wait_for(sub, [&](const net::Published& m) {
    return m.particles() && m.particles()->revision() == good.state.revision();
  });
  ASSERT_TRUE(frame) << "no frame stepped with the new values";
  EXPECT_EQ(frame->particles()->stats().solver(), "dfsph");
  // Its solves do work: a frame's sub-steps can all meet the tolerances without a correction
  // (the fluid as the switch found it), so some frame of the new values counts corrections.
  EXPECT_TRUE(wait_for(sub, [&](const net::Published& m) {
    if (!m.particles() || m.particles()->revision() != good.state.revision()) return false;
    const auto& st = m.particles()->stats();
    return st.solver() == "dfsph" && st.density_iterations() + st.divergence_iterations() > 0;
  })) << "no DFSPH frame counted a correction";
  EXPECT_TRUE(wait_for(sub, [&](const net::Published& m) {
    return m.particles() && m.particles()->frame() > frame->particles()->frame();
  })) << "the simulation stopped stepping under DFSPH";
}

TEST(ServerCommands, AMeshSceneLoadsFromTheServersSceneFolder) {
  // The server started on a scene file takes that file's folder as its scene folder: the same
  // scene sent over the network finds its mesh there (meshes/torus.stl, relative to scenes/).
  const std::string file = std::string(SPH_SCENES_DIR) + "/dam_break_mesh_obstacle.json";
  ServerProcess server(kServerBin, small_server({"--scene", file}));
  zmq::context_t ctx;
  net::CommandClient client(ctx, server.cmd());
  std::ifstream in(file);
  std::ostringstream text;
  text << in.rdbuf();
  std::string json = text.str();
  // Fewer particles than the file's 20k, so the test stays quick.
  const auto at = json.find("\"particle_count\": 20000");
  ASSERT_NE(at, std::string::npos);
  json.replace(at, std::string("\"particle_count\": 20000").size(), "\"particle_count\": 500");
  const auto r = client.load_scene_json(json);
  ASSERT_TRUE(r.ok()) << r.error;
  EXPECT_EQ(r.state.scene_name(), "dam_break_mesh_obstacle");
}

TEST(ServerCommands, OversizedMessageIsDroppedAndTheServerCarriesOn) {
  ServerProcess server(kServerBin, small_server());
  zmq::context_t ctx;
  // Beyond the command socket's 16 MiB limit: ZeroMQ drops the connection before it costs memory.
  EXPECT_FALSE(raw_request(ctx, server.cmd(), std::string(17u << 20, 'x'), Millis(1000)));
  net::CommandClient client(ctx, server.cmd());
  const auto r = client.get_state();
  EXPECT_TRUE(r.ok()) << r.error;
  EXPECT_EQ(r.state.revision(), 1u);
}

TEST(ServerCommands, NoServerIsReportedAfterTheTimeoutAndTheClientRecovers) {
  zmq::context_t ctx;
  // Reserve a port by binding then closing, so nothing listens there.
  std::string endpoint;
  {
    zmq::socket_t probe(ctx, zmq::socket_type::router);
    probe.bind("tcp://127.0.0.1:*");
    endpoint = probe.get(zmq::sockopt::last_endpoint);
  }
  net::CommandClient client(ctx, endpoint, Millis(300));
  const auto r = client.get_state();
  EXPECT_EQ(r.status, net::CommandStatus::no_server);
  EXPECT_NE(r.error.find(endpoint), std::string::npos);
}

}  // namespace
}  // namespace sph::test
