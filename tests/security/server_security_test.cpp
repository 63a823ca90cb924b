// End-to-end: the real sph-server with CURVE keys on ephemeral loopback ports, and the real
// sphctl. A steering key steers; a watch-only key gets frames and NOT_ALLOWED for commands; an
// unknown key, or no key, gets nothing at all; a remote endpoint without keys is refused with the
// how-to.
#include <gtest/gtest.h>
#include <sys/stat.h>

#include <thread>

#include "../support/temp_dir.h"
#include "client.h"
#include "codec.h"
#include "commands.h"
#include "curve_keys.h"
#include "process.h"
#include "topics.h"

namespace sph::test {
namespace {

using namespace std::chrono_literals;
const std::string kServerBin = SPH_SERVER_BIN;
const std::string kSphctlBin = SPHCTL_BIN;

std::optional<net::Published> wait_for_particles(net::Subscriber& sub,
                                                 std::chrono::milliseconds timeout) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (std::chrono::steady_clock::now() < deadline)
    if (auto msg = sub.poll(50ms); msg && msg->particles()) return msg;
  return std::nullopt;
}

// Key files the way a user makes them: `sphctl keygen` for every party, public keys copied into
// the server's allow-list folders.
class CurveServer : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto& d = dir_.path();
    for (const char* name : {"server", "alice", "bob", "eve"}) {
      const auto r = run_program(kSphctlBin, {"keygen", name, "--dir", (d / "keys").string()});
      ASSERT_EQ(r.exit_code, 0) << r.err;
      ASSERT_NE(r.out.find("public key"), std::string::npos) << r.out;
    }
    std::filesystem::create_directories(d / "steer");
    std::filesystem::create_directories(d / "watch");
    std::filesystem::copy_file(d / "keys/alice.key", d / "steer/alice.key");
    std::filesystem::copy_file(d / "keys/bob.key", d / "watch/bob.key");
    server_ = std::make_unique<ServerProcess>(
        kServerBin,
        std::vector<std::string>{"--threads", "1", "--set", "particle_count=300", "--curve-secret",
                                 (d / "keys/server.key_secret").string(), "--allow-steer",
                                 (d / "steer").string(), "--allow-watch", (d / "watch").string()});
  }

  net::ClientSecurity keys_of(const std::string& name) {
    const auto& d = dir_.path();
    return net::ClientSecurity(net::ClientSecurityOptions{
        (d / "keys" / (name + ".key_secret")).string(), (d / "keys/server.key").string()});
  }

  TempDir dir_;
  zmq::context_t context_;
  std::unique_ptr<ServerProcess> server_;
};

TEST_F(CurveServer, SteeringKeySteersAndWatches) {
  net::Subscriber sub(context_, server_->pub(), 4, keys_of("alice"));
  sub.subscribe(net::kTopicParticles);
  EXPECT_TRUE(wait_for_particles(sub, 5000ms));
  net::CommandClient client(context_, server_->cmd(), 3000ms, keys_of("alice"));
  const auto r = client.set({{"viscosity", 0.75}});
  ASSERT_TRUE(r.ok()) << r.error;
  EXPECT_EQ(net::find_parameter(r.state, "viscosity")->value(), 0.75);
  EXPECT_TRUE(r.state.may_steer());
}

TEST_F(CurveServer, WatchOnlyKeyGetsFramesAndNotAllowed) {
  net::Subscriber sub(context_, server_->pub(), 4, keys_of("bob"));
  sub.subscribe(net::kTopicParticles);
  EXPECT_TRUE(wait_for_particles(sub, 5000ms));

  net::CommandClient client(context_, server_->cmd(), 3000ms, keys_of("bob"));
  const auto state = client.get_state();
  ASSERT_TRUE(state.ok()) << state.error;
  EXPECT_FALSE(state.state.may_steer()) << "a watcher's state must say it may not steer";
  const double viscosity = net::find_parameter(state.state, "viscosity")->value();

  for (auto result : {client.set({{"viscosity", viscosity + 1}}), client.pause(), client.restart(),
                      client.step(1)}) {
    EXPECT_EQ(result.status, net::CommandStatus::server_error);
    EXPECT_EQ(result.code, v1::NOT_ALLOWED);
    EXPECT_NE(result.error.find("not allowed to steer"), std::string::npos) << result.error;
    EXPECT_FALSE(result.state.may_steer());
  }
  // Nothing changed.
  const auto after = client.get_state();
  ASSERT_TRUE(after.ok());
  EXPECT_EQ(net::find_parameter(after.state, "viscosity")->value(), viscosity);
  EXPECT_FALSE(after.state.paused());
}

TEST_F(CurveServer, WatchOnlyKeyCannotAddMoveOrRemoveBodies) {
  net::CommandClient alice(context_, server_->cmd(), 3000ms, keys_of("alice"));
  v1::Body ball;
  ball.set_shape("sphere");
  ball.set_kind("kinematic");
  ball.set_radius(0.05);
  for (double v : {0.0, 0.3, 0.0}) ball.add_position(v);
  const auto added = alice.add_body(ball);
  ASSERT_TRUE(added.ok()) << added.error;

  net::CommandClient bob(context_, server_->cmd(), 3000ms, keys_of("bob"));
  net::commands::BodyMotion drag;
  drag.position = {0.1, 0.3, 0.0};
  drag.velocity = {1.0, 0.0, 0.0};
  for (auto result : {bob.add_body(ball), bob.remove_body(added.body_id),
                      bob.send(net::commands::move_body(added.body_id, drag))}) {
    EXPECT_EQ(result.status, net::CommandStatus::server_error);
    EXPECT_EQ(result.code, v1::NOT_ALLOWED) << result.error;
    EXPECT_FALSE(result.state.may_steer());
  }
  // One body still, where alice put it.
  const auto after = alice.get_state();
  ASSERT_TRUE(after.ok());
  ASSERT_EQ(after.state.bodies_size(), 1);
  EXPECT_FLOAT_EQ(after.state.bodies(0).pose().position(0), 0.0f);
  EXPECT_FLOAT_EQ(after.state.bodies(0).pose().velocity(0), 0.0f);
}

TEST_F(CurveServer, UnknownKeyGetsNothing) {
  net::Subscriber sub(context_, server_->pub(), 4, keys_of("eve"));
  sub.subscribe(net::kTopicParticles);
  sub.subscribe(net::kTopicState);
  EXPECT_FALSE(sub.poll(1500ms)) << "ZAP must refuse a key on no allow-list";
  net::CommandClient client(context_, server_->cmd(), 1000ms, keys_of("eve"));
  EXPECT_EQ(client.get_state().status, net::CommandStatus::no_server);
  // Alice still gets in after the refusals.
  net::CommandClient alice(context_, server_->cmd(), 3000ms, keys_of("alice"));
  EXPECT_TRUE(alice.get_state().ok());
}

TEST_F(CurveServer, PlainClientGetsNothing) {
  net::Subscriber sub(context_, server_->pub(), 4);
  sub.subscribe("");
  EXPECT_FALSE(sub.poll(1000ms));
  net::CommandClient client(context_, server_->cmd(), 1000ms);
  EXPECT_EQ(client.get_state().status, net::CommandStatus::no_server);
}

TEST_F(CurveServer, SphctlWithKeys) {
  const auto& d = dir_.path();
  auto sphctl = [&](const std::string& who, std::vector<std::string> args,
                    const char* timeout = "3") {
    std::vector<std::string> all{"--cmd",        server_->cmd(),
                                 "--pub",        server_->pub(),
                                 "--curve-key",  (d / "keys" / (who + ".key_secret")).string(),
                                 "--server-key", (d / "keys/server.key").string(),
                                 "--timeout",    timeout};
    all.insert(all.end(), args.begin(), args.end());
    return run_program(kSphctlBin, all);
  };
  auto r = sphctl("alice", {"set", "gravity=4"});
  EXPECT_EQ(r.exit_code, 0) << r.err;
  r = sphctl("bob", {"set", "gravity=5"});
  EXPECT_EQ(r.exit_code, 1) << r.out << r.err;
  EXPECT_NE(r.err.find("NOT_ALLOWED"), std::string::npos) << r.err;
  r = sphctl("bob", {"watch", "--frames", "2"});
  EXPECT_EQ(r.exit_code, 0) << r.err;
  r = sphctl("eve", {"get"}, "1");
  EXPECT_EQ(r.exit_code, 3) << r.out << r.err;
}

TEST(ServerOptions, RemoteEndpointWithoutKeysIsRefusedWithHowTo) {
  // 192.0.2.1 is TEST-NET-1 (RFC 5737): never a local address, so even a broken check could not
  // bind it. The refusal must come before any bind, and say how to make keys.
  const auto r = run_program(kServerBin, {"--allow-remote", "--pub", "tcp://192.0.2.1:5570",
                                          "--cmd", "tcp://127.0.0.1:*", "--threads", "1"});
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("refusing to serve tcp://192.0.2.1:5570"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("sphctl keygen"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("--insecure-open"), std::string::npos) << r.err;
}

TEST(ServerOptions, BadKeyFilesAreNamed) {
  TempDir dir;
  ASSERT_EQ(run_program(kSphctlBin, {"keygen", "server", "--dir", dir.path().string()}).exit_code,
            0);
  // The public file where the secret one belongs.
  const auto pub = (dir.path() / "server.key").string();
  auto r = run_program(kServerBin, {"--curve-secret", pub, "--allow-steer", pub, "--threads", "1"});
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("holds no secret-key"), std::string::npos) << r.err;
  // Keys without an allow-list.
  r = run_program(kServerBin, {"--curve-secret", (dir.path() / "server.key_secret").string(),
                               "--threads", "1"});
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("--allow-steer"), std::string::npos) << r.err;
}

TEST(Sphctl, KeygenWritesZcertFilesAndRefusesOverwrite) {
  TempDir dir;
  auto r = run_program(kSphctlBin, {"keygen", "laptop", "--dir", dir.path().string()});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto keys = net::read_secret_certificate(dir.path() / "laptop.key_secret");
  EXPECT_EQ(net::read_certificate(dir.path() / "laptop.key").public_key, keys.public_key);
  EXPECT_NE(r.out.find(keys.public_key), std::string::npos);
  r = run_program(kSphctlBin, {"keygen", "laptop", "--dir", dir.path().string()});
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.err.find("exists already"), std::string::npos) << r.err;
}

}  // namespace
}  // namespace sph::test
