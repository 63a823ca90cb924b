// The server's limiter on libprotobuf's log: a client sending malformed commands in a loop must
// not flood the server's stderr.
#include "protobuf_log.h"

#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "sph.pb.h"

namespace sph::server {
namespace {

using namespace std::chrono_literals;

TEST(LogLimiter, KeepsABurstPerWindowAndCountsTheRest) {
  std::vector<std::string> lines;
  LogLimiter limiter([&](const std::string& l) { lines.push_back(l); }, 5, 10s);
  const auto t0 = LogLimiter::Clock::time_point{} + 1h;
  for (int i = 0; i < 100; ++i) limiter.log("line " + std::to_string(i), t0 + i * 10ms);
  ASSERT_EQ(lines.size(), 5u);
  EXPECT_EQ(lines.front(), "line 0");
  EXPECT_EQ(lines.back(), "line 4");
  EXPECT_EQ(limiter.dropped_total(), 95u);
  // The next window starts with the count of what was left out.
  limiter.log("later", t0 + 11s);
  ASSERT_EQ(lines.size(), 7u);
  EXPECT_NE(lines[5].find("95 more"), std::string::npos) << lines[5];
  EXPECT_EQ(lines[6], "later");
}

TEST(LogLimiter, MalformedCommandsFromProtobufAreLimited) {
  std::vector<std::string> lines;
  LogLimiter limiter([&](const std::string& l) { lines.push_back(l); }, 3, 1h);
  route_protobuf_log(&limiter);
  v1::Command bad;
  bad.mutable_load_scene()->set_json("scene");
  std::string bytes = bad.SerializeAsString();
  // Break the UTF-8 of the string field's payload: proto3 strings must be valid UTF-8.
  const auto at = bytes.find("scene");
  ASSERT_NE(at, std::string::npos);
  bytes[at] = static_cast<char>(0xff);
  int refused = 0;
  for (int i = 0; i < 50; ++i) {
    v1::Command parsed;
    if (!parsed.ParseFromString(bytes)) ++refused;
  }
  route_protobuf_log(nullptr);
  EXPECT_EQ(refused, 50);
  EXPECT_EQ(lines.size(), 3u);
  EXPECT_EQ(limiter.dropped_total(), 47u);
  ASSERT_FALSE(lines.empty());
  EXPECT_NE(lines[0].find("UTF-8"), std::string::npos) << lines[0];
}

}  // namespace
}  // namespace sph::server
