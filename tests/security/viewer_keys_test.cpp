// The viewer's network session (window-free core) against a CURVE sph-server: a steering key gets
// live sliders; a watch-only key gets frames and read-only sliders, and stays read-only while the
// published states (which go to every client alike) keep arriving.
#include <gtest/gtest.h>

#include <thread>

#include "../support/temp_dir.h"
#include "curve_keys.h"
#include "process.h"
#include "viewer_session.h"

namespace sph::test {
namespace {

using namespace std::chrono_literals;
using viewer::SessionSettings;
using viewer::ViewerSession;

class ViewerWithKeys : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto& d = dir_.path();
    net::write_key_pair(net::generate_key_pair(), d, "server");
    for (const char* role : {"steer", "watch"}) {
      net::write_key_pair(net::generate_key_pair(), d / role, role);
      std::filesystem::rename(d / role / (std::string(role) + ".key_secret"),
                              d / (std::string(role) + ".key_secret"));
    }
    server_ = std::make_unique<ServerProcess>(
        SPH_SERVER_BIN,
        std::vector<std::string>{"--threads", "1", "--set", "particle_count=300", "--curve-secret",
                                 (d / "server.key_secret").string(), "--allow-steer",
                                 (d / "steer").string(), "--allow-watch", (d / "watch").string()});
  }

  SessionSettings settings(const std::string& role) {
    SessionSettings s;
    s.pub_endpoint = server_->pub();
    s.cmd_endpoint = server_->cmd();
    s.security = net::ClientSecurity(net::ClientSecurityOptions{
        (dir_.path() / (role + ".key_secret")).string(), (dir_.path() / "server.key").string()});
    return s;
  }

  // Runs the session's update loop for `how_long`, as the viewer's frame loop would.
  static void run(ViewerSession& session, std::chrono::milliseconds how_long) {
    const auto until = std::chrono::steady_clock::now() + how_long;
    while (std::chrono::steady_clock::now() < until) {
      session.update();
      std::this_thread::sleep_for(10ms);
    }
  }

  // Runs the update loop until `done` holds or 10 s have passed (a loaded machine is slow).
  template <class F>
  static void run_until(ViewerSession& session, F&& done) {
    const auto until = std::chrono::steady_clock::now() + 10s;
    while (!done() && std::chrono::steady_clock::now() < until) {
      session.update();
      std::this_thread::sleep_for(10ms);
    }
  }

  TempDir dir_;
  std::unique_ptr<ServerProcess> server_;
};

TEST_F(ViewerWithKeys, SteeringKeyGetsLiveSliders) {
  ViewerSession session(settings("steer"));
  // Until the sliders are live, not for a fixed 2 s: a loaded machine may take longer to answer.
  run_until(session,
            [&] { return session.particles() != nullptr && !session.sliders().read_only(); });
  EXPECT_NE(session.particles(), nullptr);
  EXPECT_FALSE(session.sliders().read_only());
}

TEST_F(ViewerWithKeys, WatchOnlyKeyGetsFramesAndReadOnlySliders) {
  ViewerSession session(settings("watch"));
  // Until the server has answered: read-only before any reply says nothing about the key.
  run_until(session, [&] {
    return session.particles() != nullptr && session.sliders().has_state() &&
           session.sliders().replied();
  });
  ASSERT_NE(session.particles(), nullptr) << "a watch-only key must get frames";
  ASSERT_TRUE(session.sliders().replied()) << "the server never answered the watcher";
  EXPECT_TRUE(session.sliders().read_only());
  // Someone with a steering key changes something: the published state reaches the watcher and
  // must not make its sliders live.
  zmq::context_t context;
  net::CommandClient steer(context, server_->cmd(), 3000ms, settings("steer").security);
  ASSERT_TRUE(steer.set({{"viscosity", 0.9}}).ok());
  const auto i = session.sliders().index_of("viscosity");
  ASSERT_TRUE(i) << "no viscosity slider";
  EXPECT_NE(session.sliders().slider(*i).value, 0.9) << "the value was there before the set";
  // Wait for the published state to carry the new value (up to 10 s on a loaded machine).
  const auto until = std::chrono::steady_clock::now() + 10s;
  while (session.sliders().slider(*i).value != 0.9 && std::chrono::steady_clock::now() < until) {
    session.update();
    std::this_thread::sleep_for(10ms);
  }
  EXPECT_EQ(session.sliders().slider(*i).value, 0.9) << "the published state never arrived";
  EXPECT_TRUE(session.sliders().read_only());
}

TEST_F(ViewerWithKeys, WatchOnlyViewerCannotDragABody) {
  zmq::context_t context;
  net::CommandClient steer(context, server_->cmd(), 3000ms, settings("steer").security);
  v1::Body ball;
  ball.set_shape("sphere");
  ball.set_kind("kinematic");
  ball.set_radius(0.05);
  for (double v : {0.0, 0.3, 0.0}) ball.add_position(v);
  const auto added = steer.add_body(ball);
  ASSERT_TRUE(added.ok()) << added.error;

  ViewerSession session(settings("watch"));
  run_until(session, [&] {
    return session.sliders().has_state() && session.sliders().replied() &&
           !session.bodies().empty();
  });
  ASSERT_EQ(session.bodies().size(), 1u) << "a watcher sees the bodies";
  ASSERT_TRUE(session.sliders().replied()) << "the server never answered the watcher";
  EXPECT_FALSE(session.may_steer());
  // A drag in a watch-only viewer sends nothing (the panel says it may only watch).
  session.move_body(added.body_id, {0.2f, 0.3f, 0.0f}, {1.0f, 0.0f, 0.0f});
  run(session, 1000ms);
  EXPECT_EQ(session.last_command_error(), "") << "a move was sent and refused";
  const auto after = steer.get_state();
  ASSERT_TRUE(after.ok());
  ASSERT_EQ(after.state.bodies_size(), 1);
  EXPECT_FLOAT_EQ(after.state.bodies(0).pose().position(0), 0.0f);
}

}  // namespace
}  // namespace sph::test
