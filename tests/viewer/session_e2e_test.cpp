// The viewer's network session against a real sph-server, without a window: late joining,
// subscriptions that follow the display toggles and drawing modes (the mesh only in the mesh mode),
// sliders that send one set per drag and follow changes made elsewhere, pending values and Restart,
// pause, and reconnecting to a server that went away and came back.
#include <gtest/gtest.h>

#include <chrono>
#include <cstring>
#include <thread>

#include "client.h"
#include "codec.h"
#include "commands.h"
#include "solver_hud.h"
#include "test_support.h"
#include "topics.h"
#include "viewer_session.h"

namespace sph::viewer {
namespace {

using namespace std::chrono_literals;
using test::eventually;

SessionSettings settings_for(const test::ServerEndpoints& e) {
  SessionSettings s;
  s.pub_endpoint = e.pub;
  s.cmd_endpoint = e.cmd;
  return s;
}

double shown(const ViewerSession& session, const char* name) {
  const auto& m = session.sliders();
  return m.slider(m.index_of(name).value()).shown;
}

// A second client, as sphctl or another viewer would be.
struct OtherClient {
  explicit OtherClient(const std::string& cmd) : client(context, cmd, 5000ms) {}
  zmq::context_t context;
  net::CommandClient client;
};

// Until the first reply the session does not know whether it may steer (a state published to
// every client says nothing about this one's key), and the panel takes no input: a test that
// edits waits for both the state and that reply (a published state alone let a drag through
// unsent, 3 of 12 runs).
bool ready_to_steer(ViewerSession& session) {
  return eventually([&] { return session.sliders().has_state() && !session.sliders().read_only(); },
                    15s, [&] { session.update(); });
}

TEST(ViewerTopics, FollowTheDisplayToggles) {
  using S = std::set<std::string>;
  EXPECT_EQ(viewer_topics(false, false), (S{"state", "particles/plain"}));
  EXPECT_EQ(viewer_topics(true, false), (S{"state", "particles/plain", "mesh"}));
  EXPECT_EQ(viewer_topics(false, true), (S{"state", "particles/speed"}));
  EXPECT_EQ(viewer_topics(true, true), (S{"state", "particles/speed", "mesh"}));
}

TEST(ViewerTopics, FollowTheDrawMode) {
  using S = std::set<std::string>;
  EXPECT_EQ(viewer_topics(DrawMode::particles, false), (S{"state", "particles/plain"}));
  EXPECT_EQ(viewer_topics(DrawMode::surface, false), (S{"state", "particles/plain"}));
  EXPECT_EQ(viewer_topics(DrawMode::mesh, false), (S{"state", "particles/plain", "mesh"}));
  EXPECT_EQ(viewer_topics(DrawMode::particles, true), (S{"state", "particles/speed"}));
  // The surface is drawn from positions alone: no speeds even while colouring by speed is on.
  EXPECT_EQ(viewer_topics(DrawMode::surface, true), (S{"state", "particles/plain"}));
  EXPECT_EQ(viewer_topics(DrawMode::mesh, true), (S{"state", "particles/speed", "mesh"}));
}

TEST(ViewerSession, TabThroughTheModesSubscribesToTheMeshInTheMeshModeOnly) {
  auto server = test::start_server({"--scene", test::test_scene()});
  ViewerSession session(settings_for(server.endpoints));
  session.set_colour_by_speed(true);
  ASSERT_TRUE(
      eventually([&] { return session.particles() != nullptr; }, 15s, [&] { session.update(); }));
  const DrawModeSupport all;
  const std::string mesh_topic(net::kTopicMesh);

  // particles -> surface: particle frames (plain ones) go on coming, no mesh, none built.
  session.set_draw_mode(next_draw_mode(session.draw_mode(), all));
  ASSERT_EQ(session.draw_mode(), DrawMode::surface);
  EXPECT_EQ(session.topics(), viewer_topics(DrawMode::surface, true));
  EXPECT_EQ(session.topics().count(mesh_topic), 0u);
  const auto before = session.particle_generation();
  ASSERT_TRUE(eventually([&] { return session.particle_generation() > before + 3; }, 15s,
                         [&] { session.update(); }));
  eventually([] { return false; }, 1000ms, [&] { session.update(); });
  EXPECT_EQ(session.mesh(), nullptr);
  EXPECT_TRUE(session.particles()->speed().empty()) << "speeds are not drawn in the surface mode";
  EXPECT_EQ(session.particles()->stats().mesh_ms(), 0.0) << "the server built a mesh for nobody";

  // surface -> mesh: the mesh comes.
  session.set_draw_mode(next_draw_mode(session.draw_mode(), all));
  ASSERT_EQ(session.draw_mode(), DrawMode::mesh);
  EXPECT_EQ(session.topics().count(mesh_topic), 1u);
  ASSERT_TRUE(eventually([&] { return session.mesh() != nullptr; }, 20s, [&] { session.update(); }))
      << "no mesh frame in the mesh mode";

  // mesh -> particles: the mesh goes again.
  session.set_draw_mode(next_draw_mode(session.draw_mode(), all));
  ASSERT_EQ(session.draw_mode(), DrawMode::particles);
  EXPECT_EQ(session.topics(), viewer_topics(DrawMode::particles, true));
  eventually([] { return false; }, 1000ms, [&] { session.update(); });
  EXPECT_EQ(session.mesh(), nullptr);
}

TEST(ViewerSession, ConnectingUntilAServerAnswers) {
  test::TempDir dir;
  SessionSettings s;
  s.pub_endpoint = "ipc://" + (dir.path() / "pub").string();
  s.cmd_endpoint = "ipc://" + (dir.path() / "cmd").string();
  ViewerSession session(s);
  session.update();
  EXPECT_EQ(session.connection(), ConnectionState::connecting);
  EXPECT_EQ(session.particles(), nullptr);
  EXPECT_TRUE(session.sliders().read_only());
}

TEST(ViewerSession, JoinsLateGetsStateAndFrames) {
  auto server = test::start_server({"--scene", test::test_scene(), "--paused"});
  ViewerSession session(settings_for(server.endpoints));
  // The frames and the published state may come before the first reply, which alone says that
  // this client may steer: wait for all three.
  ASSERT_TRUE(eventually([&] { return session.particles() && session.sliders().has_state(); }, 15s,
                         [&] { session.update(); }))
      << server.process->process().output();
  EXPECT_TRUE(ready_to_steer(session));
  EXPECT_EQ(session.connection(), ConnectionState::connected);
  EXPECT_GT(session.particles()->particle_count(), 0u);
  EXPECT_TRUE(session.sliders().paused());
  EXPECT_EQ(session.topics(), viewer_topics(false, false));
}

TEST(ViewerSession, MeshFramesArriveOnlyWhileTheMeshIsShown) {
  auto server = test::start_server({"--scene", test::test_scene()});
  ViewerSession session(settings_for(server.endpoints));
  ASSERT_TRUE(
      eventually([&] { return session.particles() != nullptr; }, 15s, [&] { session.update(); }));
  // Not subscribed: no mesh comes, and the server builds none.
  const auto watched = eventually([] { return false; }, 1500ms, [&] { session.update(); });
  (void)watched;
  EXPECT_EQ(session.mesh(), nullptr);
  EXPECT_EQ(session.topics().count(std::string(net::kTopicMesh)), 0u);
  EXPECT_EQ(session.particles()->stats().mesh_ms(), 0.0);

  session.set_mesh_visible(true);
  EXPECT_EQ(session.topics().count(std::string(net::kTopicMesh)), 1u);
  ASSERT_TRUE(eventually([&] { return session.mesh() != nullptr; }, 20s, [&] { session.update(); }))
      << "no mesh frame after subscribing";
  EXPECT_GT(session.mesh()->triangle_count(), 0u);

  session.set_mesh_visible(false);
  EXPECT_EQ(session.topics().count(std::string(net::kTopicMesh)), 0u);
  eventually([] { return false; }, 1000ms, [&] { session.update(); });
  EXPECT_EQ(session.mesh(), nullptr);
}

TEST(ViewerSession, SpeedsOnlyWhenColouringBySpeed) {
  auto server = test::start_server({"--scene", test::test_scene(), "--paused"});
  ViewerSession session(settings_for(server.endpoints));
  ASSERT_TRUE(
      eventually([&] { return session.particles() != nullptr; }, 15s, [&] { session.update(); }));
  EXPECT_TRUE(session.particles()->speed().empty());
  session.set_colour_by_speed(true);
  ASSERT_TRUE(eventually([&] { return !session.particles()->speed().empty(); }, 10s,
                         [&] { session.update(); }));
  EXPECT_EQ(session.particles()->speed().size(), session.particles()->particle_count() * 4u);
}

TEST(ViewerSession, ReleasedSliderSendsOneSetThatTheServerTakes) {
  auto server = test::start_server({"--scene", test::test_scene(), "--paused"});
  ViewerSession session(settings_for(server.endpoints));
  ASSERT_TRUE(ready_to_steer(session));
  OtherClient other(server.endpoints.cmd);
  const auto before = other.client.get_state();
  ASSERT_TRUE(before.ok()) << before.error;

  const std::size_t i = session.sliders().index_of("viscosity").value();
  for (double v : {1.0, 1.5, 2.25}) session.sliders().edit(i, v);  // one drag
  session.commit_slider(i);
  ASSERT_TRUE(eventually([&] { return !session.sliders().slider(i).sent.has_value(); }, 10s,
                         [&] { session.update(); }));
  EXPECT_EQ(session.sliders().slider(i).error, "");
  const auto after = other.client.get_state();
  ASSERT_TRUE(after.ok()) << after.error;
  EXPECT_DOUBLE_EQ(net::find_parameter(after.state, "viscosity")->value(), 2.25);
  // Exactly one change reached the server.
  EXPECT_EQ(after.state.revision(), before.state.revision() + 1);
}

TEST(ViewerSession, RefusedSetPutsTheSliderBackAndShowsWhy) {
  // The table allows a million particles; this server's memory limit does not.
  auto server =
      test::start_server({"--scene", test::test_scene(), "--paused", "--max-particles", "5000"});
  ViewerSession session(settings_for(server.endpoints));
  ASSERT_TRUE(ready_to_steer(session));
  const std::size_t n = session.sliders().index_of("particle_count").value();
  const double before = session.sliders().slider(n).shown;
  session.sliders().edit(n, 200000);
  session.commit_slider(n);
  ASSERT_TRUE(eventually([&] { return !session.sliders().slider(n).sent.has_value(); }, 10s,
                         [&] { session.update(); }));
  EXPECT_DOUBLE_EQ(session.sliders().slider(n).shown, before);
  EXPECT_FALSE(session.sliders().slider(n).pending());
  EXPECT_NE(session.sliders().slider(n).error.find("particle"), std::string::npos)
      << session.sliders().slider(n).error;
}

TEST(ViewerSession, SlidersFollowChangesMadeElsewhere) {
  auto server = test::start_server({"--scene", test::test_scene(), "--paused"});
  ViewerSession session(settings_for(server.endpoints));
  ASSERT_TRUE(
      eventually([&] { return session.sliders().has_state(); }, 15s, [&] { session.update(); }));
  OtherClient other(server.endpoints.cmd);
  ASSERT_TRUE(other.client.set({{"stiffness", 5000}, {"rotation_speed", -1.5}}).ok());
  EXPECT_TRUE(eventually([&] { return shown(session, "stiffness") == 5000; }, 10s,
                         [&] { session.update(); }));
  EXPECT_DOUBLE_EQ(shown(session, "rotation_speed"), -1.5);
}

TEST(ViewerSession, ParticleCountIsPendingUntilRestartWhichKeepsTheValues) {
  auto server = test::start_server({"--scene", test::test_scene(), "--paused"});
  ViewerSession session(settings_for(server.endpoints));
  ASSERT_TRUE(ready_to_steer(session));
  auto& m = session.sliders();
  const std::size_t n = m.index_of("particle_count").value();
  const std::size_t visc = m.index_of("viscosity").value();
  const double running = m.slider(n).value;
  m.edit(visc, 3.0);
  session.commit_slider(visc);
  m.edit(n, 2000);
  session.commit_slider(n);
  ASSERT_TRUE(eventually([&] { return !m.slider(n).sent && !m.slider(visc).sent; }, 10s,
                         [&] { session.update(); }));
  EXPECT_TRUE(m.slider(n).pending());
  EXPECT_DOUBLE_EQ(m.slider(n).shown, 2000);
  EXPECT_DOUBLE_EQ(m.slider(n).value, running);

  session.restart();
  ASSERT_TRUE(eventually([&] { return !m.slider(n).pending(); }, 20s, [&] { session.update(); }))
      << session.last_command_error();
  EXPECT_DOUBLE_EQ(m.slider(n).value, 2000);
  EXPECT_DOUBLE_EQ(m.slider(visc).shown, 3.0);
}

// The solver choice end to end: one pick reaches the running server, the panel's controls swap to
// DFSPH's, and the frames go on from where they were (no restart: the step count keeps growing)
// with the statistics the HUD shows for DFSPH.
TEST(ViewerSession, PickingDfsphSwapsTheControlsAndKeepsTheRunGoing) {
  auto server = test::start_server({"--scene", test::test_scene()});
  ViewerSession session(settings_for(server.endpoints));
  auto& m = session.sliders();
  ASSERT_TRUE(eventually([&] { return session.particles() && session.particles()->frame() >= 5; },
                         20s, [&] { session.update(); }))
      << server.process->process().output();
  ASSERT_TRUE(eventually([&] { return !m.read_only(); }, 10s, [&] { session.update(); }));
  EXPECT_EQ(m.solver(), "mueller2003");
  EXPECT_EQ(session.particles()->stats().solver(), "mueller2003");
  const std::size_t choice = m.index_of("solver").value();
  const std::size_t stiffness = m.index_of("stiffness").value();
  const std::size_t tolerance = m.index_of("dfsph_density_tolerance").value();
  EXPECT_TRUE(m.enabled(stiffness));
  EXPECT_FALSE(m.enabled(tolerance));
  const std::uint64_t frame_before = session.particles()->frame();

  m.edit(choice, 1.0);
  session.commit_slider(choice);
  ASSERT_TRUE(eventually([&] { return m.solver() == "dfsph"; }, 10s, [&] { session.update(); }));
  EXPECT_EQ(m.slider(choice).error, "");
  EXPECT_FALSE(m.enabled(stiffness));
  EXPECT_TRUE(m.enabled(tolerance));
  ASSERT_TRUE(eventually([&] { return session.particles()->stats().solver() == "dfsph"; }, 10s,
                         [&] { session.update(); }));
  const auto& frame = *session.particles();
  EXPECT_GT(frame.frame(), frame_before);  // a restart would count from 0 again
  std::string hud;
  for (const auto& line : solver_hud_lines(frame.stats(), m)) hud += line.text + "\n";
  EXPECT_NE(hud.find("Iterations"), std::string::npos) << hud;
  EXPECT_NE(hud.find("tolerance"), std::string::npos) << hud;
}

TEST(ViewerSession, PauseKeyTogglesThroughCommands) {
  auto server = test::start_server({"--scene", test::test_scene(), "--paused"});
  ViewerSession session(settings_for(server.endpoints));
  ASSERT_TRUE(ready_to_steer(session));
  ASSERT_TRUE(session.sliders().paused());
  session.toggle_pause();
  EXPECT_TRUE(
      eventually([&] { return !session.sliders().paused(); }, 10s, [&] { session.update(); }));
  session.toggle_pause();
  EXPECT_TRUE(
      eventually([&] { return session.sliders().paused(); }, 10s, [&] { session.update(); }));
}

TEST(ViewerSession, ReconnectsWhenTheServerComesBack) {
  test::TempDir dir;
  const std::string pub = "ipc://" + (dir.path() / "pub").string();
  const std::string cmd = "ipc://" + (dir.path() / "cmd").string();
  auto first = test::start_server({"--scene", test::test_scene(), "--paused"}, pub, cmd);
  ViewerSession session(settings_for(first.endpoints));
  ASSERT_TRUE(
      eventually([&] { return session.sliders().has_state(); }, 15s, [&] { session.update(); }));
  EXPECT_EQ(session.connection(), ConnectionState::connected);

  first.process->process().kill_now();
  EXPECT_TRUE(eventually([&] { return session.connection() == ConnectionState::disconnected; }, 10s,
                         [&] { session.update(); }));

  // A new server on the same endpoints, with another viscosity and its revisions from zero.
  auto second = test::start_server(
      {"--scene", test::test_scene(), "--paused", "--set", "viscosity=4"}, pub, cmd);
  EXPECT_TRUE(eventually(
      [&] {
        return session.connection() == ConnectionState::connected &&
               shown(session, "viscosity") == 4.0;
      },
      15s, [&] { session.update(); }))
      << "connection " << to_string(session.connection()) << ", viscosity "
      << shown(session, "viscosity");
}

}  // namespace
}  // namespace sph::viewer

// --- Compact frames ------------------------------------------------------------------------------

namespace sph::viewer {
namespace {

TEST(ViewerTopics, CompactFramesTakeTheCompactTopicOfTheChosenRate) {
  using S = std::set<std::string>;
  const FrameChoice every2{true, 2, false};
  EXPECT_EQ(viewer_topics(DrawMode::particles, false, every2), (S{"state", "compact/plain/2"}));
  EXPECT_EQ(viewer_topics(DrawMode::particles, true, every2), (S{"state", "compact/speed/2"}));
  EXPECT_EQ(viewer_topics(DrawMode::surface, true, every2), (S{"state", "compact/plain/2"}));
  EXPECT_EQ(viewer_topics(DrawMode::mesh, false, every2),
            (S{"state", "compact/plain/2", "compact/mesh"}));
  EXPECT_EQ(viewer_topics(DrawMode::mesh, false, every2, /*compact_mesh=*/false),
            (S{"state", "compact/plain/2", "mesh"}));
  EXPECT_EQ(viewer_topics(DrawMode::mesh, true, FrameChoice{}),
            viewer_topics(DrawMode::mesh, true));
}

TEST(ViewerSession, AsksForCompactFramesAndDrawsTheirDecodedPositions) {
  auto server = test::start_server({"--scene", test::test_scene()});
  SessionSettings settings = settings_for(server.endpoints);
  settings.frames = FrameChoice{true, 1, false};
  ViewerSession session(settings);
  session.set_colour_by_speed(true);
  EXPECT_EQ(session.topics().count(net::compact_topic(true, 1)), 1u);
  ASSERT_TRUE(
      eventually([&] { return session.particles() != nullptr; }, 15s, [&] { session.update(); }));
  const auto* frame = session.particles();
  EXPECT_GT(frame->particle_count(), 0u);
  EXPECT_EQ(frame->positions().size(), frame->particle_count() * 12u);
  EXPECT_EQ(frame->speed().size(), frame->particle_count() * 4u);
  EXPECT_FALSE(net::check_particle_frame(*frame)) << "decoded frame fails the float checks";
  EXPECT_TRUE(session.link().compact);
  // The HUD's figures: bytes per second over whole seconds, frames counted by their ticks.
  ASSERT_TRUE(eventually([&] { return session.link().bytes_per_second > 0; }, 10s,
                         [&] { session.update(); }));
  // The count grows with the server's step rate, which a loaded machine slows: wait for it.
  EXPECT_TRUE(eventually([&] { return session.link().frames_received > 5u; }, 20s,
                         [&] { session.update(); }))
      << session.link().frames_received << " frames";
  EXPECT_TRUE(session.link().note.empty()) << session.link().note;

  // Back to float32 at once when asked.
  session.set_frame_choice(FrameChoice{});
  EXPECT_EQ(session.topics().count(std::string(net::kTopicParticlesSpeed)), 1u);
  EXPECT_FALSE(session.link().compact);
}

TEST(ViewerSession, CompactFramesBringCompactMeshes) {
  auto server = test::start_server({"--scene", test::test_scene(), "--set", "mesh_rate=20"});
  SessionSettings settings = settings_for(server.endpoints);
  settings.frames = FrameChoice{true, 1, false};
  ViewerSession session(settings);
  session.set_draw_mode(DrawMode::mesh);
  EXPECT_EQ(session.topics().count(std::string(net::kTopicCompactMesh)), 1u);
  EXPECT_EQ(session.topics().count(std::string(net::kTopicMesh)), 0u);
  ASSERT_TRUE(
      eventually([&] { return session.mesh() != nullptr; }, 20s, [&] { session.update(); }));
  const auto* mesh = session.mesh();
  EXPECT_GT(mesh->triangle_count(), 0u);
  EXPECT_EQ(mesh->vertices().size(), mesh->vertex_count() * 12u);
  EXPECT_EQ(mesh->normals().size(), mesh->vertex_count() * 12u);
  EXPECT_FALSE(net::check_mesh_frame(*mesh)) << "decoded mesh fails the float checks";
  EXPECT_TRUE(session.link().note.empty()) << session.link().note;
}

TEST(ViewerSession, AViewerThatMissesFramesLowersItsOwnRate) {
  // Many frames a second, a server queue of one message per subscriber, and a viewer that stops
  // reading for a while: the link (here the viewer itself) cannot keep up, frames are missed, and
  // the session asks for every second frame or fewer.
  // Paused: a paused server publishes at its rate however long a step of 20000 particles takes.
  // Over ipc: a resting lattice's compact frame is about 600 bytes, and loopback TCP's kernel
  // buffers (megabytes) held all 3 s of them, so not reading missed nothing; only the server's own
  // queue of one dropped 9-13% of the frames while the session read, under the 15% that lowers
  // the rate (the test failed 2 of 6 runs quiet, 5 of 8 beside two busy processes). A Unix
  // socket's buffer (about 200 kB) holds a few hundred: the 3 s miss some 2600 of 2800.
  test::TempDir dir;
  auto server = test::start_server({"--scene", test::test_scene(), "--paused", "--rate", "1000",
                                    "--subscriber-queue", "1", "--set", "particle_count=20000"},
                                   "ipc://" + (dir.path() / "pub").string(),
                                   "ipc://" + (dir.path() / "cmd").string());
  SessionSettings settings = settings_for(server.endpoints);
  settings.frames = FrameChoice{true, 1, true};
  settings.rate_window = 1000ms;
  ViewerSession session(settings);
  ASSERT_TRUE(
      eventually([&] { return session.particles() != nullptr; }, 30s, [&] { session.update(); }));
  EXPECT_EQ(session.link().divider, 1);
  bool lowered = false;
  for (int round = 0; round < 5 && !lowered; ++round) {
    std::this_thread::sleep_for(3s);  // not reading: the queues fill and the server drops
    lowered = eventually([&] { return session.link().divider > 1; }, 3s, [&] { session.update(); });
  }
  EXPECT_TRUE(lowered) << session.link().frames_missed << " frames missed";
  EXPECT_GT(session.link().frames_missed, 0u);
  EXPECT_EQ(session.topics().count(net::compact_topic(false, 1)), 0u);
}

TEST(ViewerSession, FloatFramesThatAreMissedGiveWayToCompactOnes) {
  // As above, with float32 frames: the session lowers the precision first.
  auto server = test::start_server({"--scene", test::test_scene(), "--paused", "--rate", "1000",
                                    "--subscriber-queue", "1", "--set", "particle_count=20000"});
  SessionSettings settings = settings_for(server.endpoints);
  settings.frames = FrameChoice{false, 1, true};
  settings.rate_window = 1000ms;
  ViewerSession session(settings);
  ASSERT_TRUE(
      eventually([&] { return session.particles() != nullptr; }, 30s, [&] { session.update(); }));
  EXPECT_FALSE(session.link().compact);
  bool lowered = false;
  for (int round = 0; round < 5 && !lowered; ++round) {
    std::this_thread::sleep_for(3s);
    lowered = eventually([&] { return session.link().compact; }, 3s, [&] { session.update(); });
  }
  EXPECT_TRUE(lowered) << session.link().frames_missed << " frames missed";
  EXPECT_EQ(session.topics().count(std::string(net::kTopicParticles)), 0u);
  EXPECT_NE(session.link().note.find("compact"), std::string::npos) << session.link().note;
}

// The body with this id among the session's, or nullptr.
const BodyModel* body_of(const ViewerSession& session, std::uint32_t id) {
  for (const auto& b : session.bodies())
    if (b.id == id) return &b;
  return nullptr;
}

TEST(ViewerSession, BodiesFollowTheFramesAndADragReachesEveryClient) {
  auto server = test::start_server({"--scene", test::test_scene(), "--paused"});
  OtherClient other(server.endpoints.cmd);
  v1::Body ball;
  ball.set_shape("sphere");
  ball.set_kind("kinematic");
  ball.set_radius(0.05);
  for (double v : {0.0, 0.3, 0.0}) ball.add_position(v);
  const auto added = other.client.add_body(ball);
  ASSERT_TRUE(added.ok()) << added.error;
  const std::uint32_t id = added.body_id;

  ViewerSession session(settings_for(server.endpoints)), second(settings_for(server.endpoints));
  const auto both = [&] {
    session.update();
    second.update();
  };
  ASSERT_TRUE(eventually([&] { return body_of(session, id) && body_of(second, id); }, 15s, both));
  ASSERT_NE(body_of(session, id), nullptr);
  EXPECT_EQ(body_of(session, id)->shape, "sphere");
  // The bodies may come with a published state, before the reply that lets this session drag and
  // that, as the first from this server, builds the shapes anew (a new generation): both failed
  // 1 run in 30 beside two busy processes.
  ASSERT_TRUE(ready_to_steer(session));
  const auto generation = session.body_shapes_generation();

  // Moved by someone else: no new revision, so no new State; the frames carry the pose.
  net::commands::BodyMotion motion;
  motion.position = {0.1, 0.25, -0.1};
  ASSERT_TRUE(other.client.send(net::commands::move_body(id, motion)).ok());
  EXPECT_TRUE(eventually(
      [&] {
        const BodyModel* b = body_of(session, id);
        return b && std::abs(b->position.x() - 0.1f) < 1e-6f;
      },
      10s, both))
      << "the frames' pose never reached the session";
  EXPECT_EQ(session.body_shapes_generation(), generation) << "a move changes no shape";

  // Dragged in this viewer: the server, and so the other viewer, see it.
  // The first move goes at once, the second waits for its reply, the third replaces the second:
  // the last target of a drag wins.
  session.move_body(id, {-0.05f, 0.2f, 0.05f}, {0.5f, 0.0f, 0.0f});
  session.move_body(id, {-0.1f, 0.2f, 0.05f}, {0.5f, 0.0f, 0.0f});
  session.move_body(id, {-0.15f, 0.2f, 0.05f}, {0.0f, 0.0f, 0.0f});
  EXPECT_TRUE(eventually(
      [&] {
        const BodyModel* b = body_of(second, id);
        return b && std::abs(b->position.x() + 0.15f) < 1e-6f;
      },
      10s, both))
      << "the drag never reached the other viewer";
  const auto state = other.client.get_state();
  ASSERT_TRUE(state.ok());
  ASSERT_EQ(state.state.bodies_size(), 1);
  EXPECT_FLOAT_EQ(state.state.bodies(0).pose().position(0), -0.15f);
  EXPECT_FLOAT_EQ(state.state.bodies(0).pose().velocity(0), 0.0f);
  EXPECT_EQ(session.last_command_error(), "");

  // Removed elsewhere: a new State, and the body goes.
  ASSERT_TRUE(other.client.remove_body(id).ok());
  EXPECT_TRUE(eventually([&] { return session.bodies().empty(); }, 10s, both));
  EXPECT_GT(session.body_shapes_generation(), generation);
}

// The fluid particles of a frame within `radius` of `centre` (world frame; the test scene's box
// does not turn).
int particles_within(const v1::ParticleFrame& frame, const Eigen::Vector3f& centre, float radius) {
  const auto& bytes = frame.positions();
  const std::size_t n = bytes.size() / (3 * sizeof(float));
  int inside = 0;
  for (std::size_t i = 0; i < n; ++i) {
    float p[3];
    std::memcpy(p, bytes.data() + 3 * sizeof(float) * i, sizeof p);
    if ((Eigen::Vector3f(p[0], p[1], p[2]) - centre).norm() < radius) ++inside;
  }
  return inside;
}

// A dynamic body dragged from a viewer (viewer/main.cpp sends the drag as these moves, the last
// with no velocity when the button is let go): every viewer sees it where the drag put it, no
// water is inside it at any step of the drag, and once let go it is the water's and gravity's
// again: a ball of half the water's density let go under water rises (a kinematic one would stay)
// and goes straight up.
TEST(ViewerSession, ADynamicBodyDraggedIntoTheWaterIsPushedUpByItOnceLetGo) {
  auto server = test::start_server({"--scene", test::pool_scene(), "--paused"});
  OtherClient other(server.endpoints.cmd);
  constexpr float radius = 0.08f;
  v1::Body ball;
  ball.set_shape("sphere");
  ball.set_kind("dynamic");
  ball.set_radius(radius);
  ball.set_density(500);
  for (double v : {0.0, 0.15, 0.0}) ball.add_position(v);  // above the water (y -0.3 .. 0)
  const auto added = other.client.add_body(ball);
  ASSERT_TRUE(added.ok()) << added.error;
  const std::uint32_t id = added.body_id;

  ViewerSession session(settings_for(server.endpoints)), second(settings_for(server.endpoints));
  const auto both = [&] {
    session.update();
    second.update();
  };
  ASSERT_TRUE(
      eventually([&] { return body_of(session, id) && body_of(second, id) && second.particles(); },
                 15s, both));
  EXPECT_EQ(body_of(second, id)->kind, "dynamic");
  // A drag before the first reply would be refused unsent (the bodies may come with a published
  // state).
  ASSERT_TRUE(ready_to_steer(session));

  // The drag, as the viewer sends it while the water runs: a target every 8 ms of simulated
  // time (two steps), each with the drag's velocity, at 1 m/s down into the water and along it.
  // Paused and stepped here, so that each target is taken before the water moves on.
  const Eigen::Vector3f corners[] = {
      {-0.15f, 0.15f, 0.0f}, {-0.15f, -0.19f, 0.0f}, {0.1f, -0.19f, 0.0f}};
  constexpr float speed = 1.0f, every = 0.008f;
  int moves = 0;
  for (int leg = 0; leg < 2; ++leg) {
    const Eigen::Vector3f from = corners[leg], to = corners[leg + 1];
    const Eigen::Vector3f velocity = speed * (to - from).normalized();
    const int n = int(std::ceil((to - from).norm() / (speed * every)));
    for (int k = 1; k <= n; ++k) {
      const Eigen::Vector3f target = from + (to - from) * (float(k) / float(n));
      session.move_body(id, target, velocity);
      ASSERT_TRUE(eventually(
          [&] {
            const BodyModel* b = body_of(second, id);
            return b && (b->position - target).norm() < 1e-6f;
          },
          10s, both))
          << "the drag to " << target.transpose() << " never reached the other viewer";
      ASSERT_TRUE(other.client.step(2).ok());
      ++moves;
    }
  }
  // Each step of the drag kept the water out of the ball (the frame of the last).
  ASSERT_TRUE(eventually([&] { return second.particles()->frame() >= std::uint64_t(2 * moves); },
                         10s, both));
  EXPECT_EQ(second.particles()->stats().fluid_inside_bodies(), 0u);
  const Eigen::Vector3f let_go = corners[2];
  session.move_body(id, let_go, Eigen::Vector3f::Zero());
  ASSERT_TRUE(eventually(
      [&] {
        const BodyModel* b = body_of(second, id);
        return b && b->velocity.norm() == 0.0f && (b->position - let_go).norm() < 1e-6f;
      },
      10s, both));
  EXPECT_EQ(session.last_command_error(), "");

  // The water around it: none inside it after a step, by the frame's positions too.
  const std::uint64_t frame = second.particles()->frame();
  ASSERT_TRUE(other.client.step(1).ok());
  ASSERT_TRUE(eventually([&] { return second.particles()->frame() > frame; }, 10s, both));
  EXPECT_EQ(second.particles()->stats().fluid_inside_bodies(), 0u);
  const float spacing = 2 * second.particles()->particle_radius();
  EXPECT_EQ(particles_within(*second.particles(), body_of(second, id)->position,
                             radius - 0.25f * spacing),
            0);

  // Let go: a buoyancy of twice its weight lifts it. With the added mass of half the displaced
  // water (a sphere's), a = g (rho_w - rho_b) / (rho_b + rho_w / 2) = g / 2: 0.1 m in 0.2 s were
  // it free of drag; it must rise a third of that.
  const std::uint64_t before = second.particles()->frame();
  const double t0 = second.particles()->sim_time();
  ASSERT_TRUE(other.client.step(50).ok());
  ASSERT_TRUE(eventually([&] { return second.particles()->frame() >= before + 50; }, 30s, both));
  const v1::ParticleFrame& after = *second.particles();
  const double rose = body_of(second, id)->position.y() - let_go.y();
  EXPECT_GT(rose, 0.033) << "let go under water, after " << after.sim_time() - t0 << " s it rose "
                         << rose << " m";
  EXPECT_LT(std::abs(body_of(second, id)->position.x() - let_go.x()), 0.05f)
      << "let go at rest, it drifted sideways";
  EXPECT_EQ(after.stats().fluid_inside_bodies(), 0u);
}

}  // namespace
}  // namespace sph::viewer
