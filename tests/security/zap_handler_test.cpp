// The ZAP handler over real CURVE sockets on loopback: which keys get in, with which role, on the
// command (ROUTER) and publish (XPUB) sockets. The end-to-end tests against sph-server are in
// server_security_test.cpp.
#include <gtest/gtest.h>

#include <chrono>
#include <thread>
#include <zmq_addon.hpp>

#include "../support/temp_dir.h"
#include "security.h"

namespace sph::net {
namespace {

using namespace std::chrono_literals;

TEST(ZapDecide, RolesFromLists) {
  const KeyPair steer = generate_key_pair(), watch = generate_key_pair();
  AccessPolicy policy{{steer.public_key}, {watch.public_key}};
  auto raw = [](const std::string& z85) {
    std::string bytes(32, '\0');
    zmq_z85_decode(reinterpret_cast<std::uint8_t*>(bytes.data()), z85.c_str());
    return bytes;
  };
  auto d = decide(policy, kZapDomainCommands, "CURVE", raw(steer.public_key));
  EXPECT_EQ(d.status, 200);
  EXPECT_EQ(d.user_id, kUserIdSteer);
  d = decide(policy, kZapDomainPublish, "CURVE", raw(watch.public_key));
  EXPECT_EQ(d.status, 200);
  EXPECT_EQ(d.user_id, kUserIdWatch);
  EXPECT_EQ(decide(policy, kZapDomainCommands, "CURVE", raw(generate_key_pair().public_key)).status,
            400);
  EXPECT_EQ(decide(policy, "other", "CURVE", raw(steer.public_key)).status, 400);
  EXPECT_EQ(decide(policy, kZapDomainCommands, "NULL", "").status, 400);
  EXPECT_EQ(decide(policy, kZapDomainCommands, "PLAIN", "user").status, 400);
  EXPECT_EQ(decide(policy, kZapDomainCommands, "CURVE", "short").status, 400);
}

// A CURVE server with a ROUTER and an XPUB on ephemeral loopback ports, and client key pairs of
// each kind, all written to key files the way a user would have them.
class CurveSockets : public ::testing::Test {
 protected:
  void SetUp() override {
    write_key_pair(generate_key_pair(), dir_.path(), "server");
    steer_ = generate_key_pair();
    watch_ = generate_key_pair();
    stranger_ = generate_key_pair();
    write_key_pair(steer_, dir_.path() / "steer", "alice");
    write_key_pair(watch_, dir_.path() / "watch", "bob");
    // Allow-list folders must hold only public keys.
    std::filesystem::remove(dir_.path() / "steer" / "alice.key_secret");
    std::filesystem::remove(dir_.path() / "watch" / "bob.key_secret");

    ServerSecurityOptions options;
    options.secret_key_file = (dir_.path() / "server.key_secret").string();
    options.allow_steer = (dir_.path() / "steer").string();
    options.allow_watch = (dir_.path() / "watch").string();
    security_ = std::make_unique<ServerSecurity>(context_, options);
    server_public_ = security_->public_key();

    router_ = zmq::socket_t(context_, zmq::socket_type::router);
    security_->configure_command_socket(router_);
    router_.bind("tcp://127.0.0.1:*");
    xpub_ = zmq::socket_t(context_, zmq::socket_type::xpub);
    security_->configure_publish_socket(xpub_);
    xpub_.bind("tcp://127.0.0.1:*");
  }

  void TearDown() override {
    router_.close();
    xpub_.close();
    security_.reset();
  }

  zmq::socket_t client(zmq::socket_type type, const KeyPair* keys, const std::string& endpoint) {
    zmq::socket_t socket(context_, type);
    socket.set(zmq::sockopt::linger, 0);
    if (keys) ClientSecurity(*keys, server_public_).configure(socket);
    socket.connect(endpoint);
    return socket;
  }

  // Sends from a DEALER with `keys` and returns the role the server sees, or nullopt when nothing
  // arrives within `wait` (ZAP refused the connection).
  std::optional<Role> role_seen_for(const KeyPair* keys, std::chrono::milliseconds wait = 1500ms) {
    zmq::socket_t dealer =
        client(zmq::socket_type::dealer, keys, router_.get(zmq::sockopt::last_endpoint));
    dealer.send(zmq::str_buffer("hello"), zmq::send_flags::dontwait);
    std::vector<zmq::pollitem_t> items{{router_.handle(), 0, ZMQ_POLLIN, 0}};
    if (zmq::poll(items, wait) == 0) return std::nullopt;
    std::vector<zmq::message_t> frames;
    EXPECT_TRUE(zmq::recv_multipart(router_, std::back_inserter(frames)));
    EXPECT_EQ(frames.size(), 2u);
    EXPECT_EQ(frames.back().to_string(), "hello");
    return security_->role_of(frames.back());
  }

  test::TempDir dir_;
  zmq::context_t context_;
  KeyPair steer_, watch_, stranger_;
  std::string server_public_;
  std::unique_ptr<ServerSecurity> security_;
  zmq::socket_t router_, xpub_;
};

TEST_F(CurveSockets, DescribesItsLists) {
  EXPECT_TRUE(security_->curve());
  EXPECT_NE(security_->describe().find("1 steering key, 1 watch-only key"), std::string::npos)
      << security_->describe();
}

TEST_F(CurveSockets, SteeringKeyGetsSteerRole) {
  EXPECT_EQ(role_seen_for(&steer_), Role::steer);
}

TEST_F(CurveSockets, WatchKeyGetsWatchRole) {
  EXPECT_EQ(role_seen_for(&watch_), Role::watch);
}

TEST_F(CurveSockets, UnknownKeyIsRefused) {
  EXPECT_EQ(role_seen_for(&stranger_, 800ms), std::nullopt);
  EXPECT_GE(security_->zap()->refused(), 1u);
}

TEST_F(CurveSockets, PlainClientIsRefused) {
  // No CURVE on the client: the handshake itself fails before ZAP is asked.
  EXPECT_EQ(role_seen_for(nullptr, 800ms), std::nullopt);
}

TEST_F(CurveSockets, ClientWithWrongServerKeyIsRefused) {
  zmq::socket_t dealer(context_, zmq::socket_type::dealer);
  dealer.set(zmq::sockopt::linger, 0);
  ClientSecurity(steer_, generate_key_pair().public_key).configure(dealer);
  dealer.connect(router_.get(zmq::sockopt::last_endpoint));
  dealer.send(zmq::str_buffer("hello"), zmq::send_flags::dontwait);
  std::vector<zmq::pollitem_t> items{{router_.handle(), 0, ZMQ_POLLIN, 0}};
  EXPECT_EQ(zmq::poll(items, 800ms), 0);
}

// Publishes until `sub` receives something or `wait` passes; true when it received.
bool receives_publications(zmq::socket_t& xpub, zmq::socket_t& sub,
                           std::chrono::milliseconds wait) {
  const auto deadline = std::chrono::steady_clock::now() + wait;
  std::vector<zmq::pollitem_t> items{{sub.handle(), 0, ZMQ_POLLIN, 0}};
  while (std::chrono::steady_clock::now() < deadline) {
    // Drain subscription messages so XPUB does not queue them.
    zmq::message_t sub_msg;
    while (xpub.recv(sub_msg, zmq::recv_flags::dontwait)) {
    }
    xpub.send(zmq::str_buffer("state"), zmq::send_flags::sndmore);
    xpub.send(zmq::str_buffer("body"), zmq::send_flags::none);
    if (zmq::poll(items, 20ms) > 0) return true;
  }
  return false;
}

TEST_F(CurveSockets, WatchAndSteerKeysReceivePublicationsStrangersDoNot) {
  const std::string endpoint = xpub_.get(zmq::sockopt::last_endpoint);
  for (const KeyPair* keys : {&watch_, &steer_}) {
    zmq::socket_t sub = client(zmq::socket_type::sub, keys, endpoint);
    sub.set(zmq::sockopt::subscribe, "");
    EXPECT_TRUE(receives_publications(xpub_, sub, 2000ms));
  }
  zmq::socket_t stranger = client(zmq::socket_type::sub, &stranger_, endpoint);
  stranger.set(zmq::sockopt::subscribe, "");
  EXPECT_FALSE(receives_publications(xpub_, stranger, 800ms));
  zmq::socket_t plain = client(zmq::socket_type::sub, nullptr, endpoint);
  plain.set(zmq::sockopt::subscribe, "");
  EXPECT_FALSE(receives_publications(xpub_, plain, 500ms));
}

TEST(OpenServer, EveryoneSteers) {
  zmq::context_t context;
  ServerSecurity open(context, ServerSecurityOptions{});
  EXPECT_FALSE(open.curve());
  zmq::message_t frame(std::string_view("x"));
  EXPECT_EQ(open.role_of(frame), Role::steer);
}

TEST(ZapHandlerLifetime, SecondHandlerOnOneContextFails) {
  zmq::context_t context;
  ZapHandler first(context, AccessPolicy{});
  EXPECT_THROW(ZapHandler(context, AccessPolicy{}), zmq::error_t);
}

}  // namespace
}  // namespace sph::net
