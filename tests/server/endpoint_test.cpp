#include <gtest/gtest.h>

#include "server_config.h"

namespace sph::server {
namespace {

TEST(Endpoint, LoopbackAndIpcAreLocal) {
  EXPECT_TRUE(endpoint_is_local("tcp://127.0.0.1:5570"));
  EXPECT_TRUE(endpoint_is_local("tcp://127.0.0.1:*"));
  EXPECT_TRUE(endpoint_is_local("tcp://localhost:5570"));
  EXPECT_TRUE(endpoint_is_local("tcp://[::1]:5570"));
  EXPECT_TRUE(endpoint_is_local("ipc:///tmp/sph.cmd"));
  EXPECT_TRUE(endpoint_is_local("inproc://x"));
}

TEST(Endpoint, EverythingElseNeedsAllowRemote) {
  for (const char* ep :
       {"tcp://*:5570", "tcp://0.0.0.0:5570", "tcp://eth0:5570", "tcp://192.168.1.2:5570",
        "tcp://127.0.0.1", "udp://127.0.0.1:1", "tcp://127.0.0.10:1"}) {
    EXPECT_FALSE(endpoint_is_local(ep)) << ep;
    EXPECT_THROW(check_endpoint_is_local(ep), std::runtime_error) << ep;
  }
}

}  // namespace
}  // namespace sph::server
