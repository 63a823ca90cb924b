// The rule "no keys, no remote server" at the option-check level (tests never bind a non-loopback
// address), and the loopback classification it rests on.
#include <gtest/gtest.h>

#include "security.h"

namespace sph::net {
namespace {

TEST(Loopback, LocalOnlyEndpoints) {
  for (const char* endpoint :
       {"tcp://127.0.0.1:5570", "tcp://127.1.2.3:*", "tcp://localhost:5571", "tcp://LOCALHOST:1",
        "tcp://[::1]:5570", "tcp://lo:5570", "ipc:///tmp/sph.cmd", "inproc://x"})
    EXPECT_TRUE(is_loopback_endpoint(endpoint)) << endpoint;
}

TEST(Loopback, EverythingElseIsRemote) {
  for (const char* endpoint :
       {"tcp://*:5570", "tcp://0.0.0.0:5570", "tcp://192.168.1.20:5570", "tcp://eth0:5570",
        "tcp://[::]:5570", "tcp://compute.example:5570", "tcp://127.0.0.1.evil:5570",
        "tcp://127.0.0:5570", "ws://127.0.0.1:5570", "pgm://eth0;239.1.1.1:5555", ""})
    EXPECT_FALSE(is_loopback_endpoint(endpoint)) << endpoint;
}

const std::vector<std::string> kRemote = {"tcp://0.0.0.0:5570", "tcp://0.0.0.0:5571"};
const std::vector<std::string> kLocal = {"tcp://127.0.0.1:5570", "tcp://127.0.0.1:5571"};

TEST(ExposurePolicy, LoopbackWithoutKeysIsFine) {
  EXPECT_EQ(check_server_security({}, kLocal), std::nullopt);
}

TEST(ExposurePolicy, RemoteWithoutKeysRefusesWithHowTo) {
  const auto message = check_server_security({}, {kLocal[0], kRemote[1]});
  ASSERT_TRUE(message.has_value());
  EXPECT_NE(message->find("tcp://0.0.0.0:5571"), std::string::npos) << *message;
  EXPECT_NE(message->find("sphctl keygen"), std::string::npos) << *message;
  EXPECT_NE(message->find("--curve-secret"), std::string::npos) << *message;
  EXPECT_NE(message->find("--allow-steer"), std::string::npos) << *message;
  EXPECT_NE(message->find("--insecure-open"), std::string::npos) << *message;
}

TEST(ExposurePolicy, RemoteOpenOnlyWhenAskedExplicitly) {
  ServerSecurityOptions open;
  open.insecure_open = true;
  EXPECT_EQ(check_server_security(open, kRemote), std::nullopt);
}

TEST(ExposurePolicy, RemoteWithKeysIsFine) {
  ServerSecurityOptions keys;
  keys.secret_key_file = "server.key_secret";
  keys.allow_watch = "watch/";
  EXPECT_EQ(check_server_security(keys, kRemote), std::nullopt);
}

TEST(ExposurePolicy, CurveWithoutAllowListIsRefused) {
  // CURVE alone admits any client key: encryption, but anyone may steer.
  ServerSecurityOptions keys;
  keys.secret_key_file = "server.key_secret";
  const auto message = check_server_security(keys, kLocal);
  ASSERT_TRUE(message.has_value());
  EXPECT_NE(message->find("--allow-steer"), std::string::npos) << *message;
}

TEST(ExposurePolicy, AllowListWithoutServerKeyIsRefused) {
  ServerSecurityOptions keys;
  keys.allow_steer = "steer/";
  const auto message = check_server_security(keys, kLocal);
  ASSERT_TRUE(message.has_value());
  EXPECT_NE(message->find("--curve-secret"), std::string::npos) << *message;
}

TEST(ExposurePolicy, OpenAndKeysContradict) {
  ServerSecurityOptions both;
  both.insecure_open = true;
  both.secret_key_file = "server.key_secret";
  both.allow_steer = "steer/";
  EXPECT_TRUE(check_server_security(both, kRemote).has_value());
}

TEST(ClientOptions, BothFilesOrNeither) {
  EXPECT_FALSE(ClientSecurity(ClientSecurityOptions{}).curve());
  EXPECT_THROW(ClientSecurity(ClientSecurityOptions{"me.key_secret", ""}), KeyError);
  EXPECT_THROW(ClientSecurity(ClientSecurityOptions{"", "server.key"}), KeyError);
}

}  // namespace
}  // namespace sph::net
