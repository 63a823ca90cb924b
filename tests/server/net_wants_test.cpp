// Which frames the subscriptions make the simulation thread build (server/net_loop.h, wants_from).
#include <gtest/gtest.h>

#include <set>
#include <string>

#include "net_loop.h"
#include "thread_messages.h"
#include "topics.h"

namespace sph::server {
namespace {

namespace tm = thread_msg;

std::uint32_t wants(std::set<std::string> subscriptions) {
  return wants_from(subscriptions);
}

TEST(NetWants, NoSubscriptionWantsNothing) {
  EXPECT_EQ(wants({}), 0);
}

TEST(NetWants, EmptySubscriptionWantsParticlesButNoMesh) {
  const std::uint32_t w = wants({""});
  EXPECT_TRUE(w & tm::kWantPlain);
  EXPECT_TRUE(w & tm::kWantSpeed);
  EXPECT_FALSE(w & tm::kWantMesh) << "an empty subscription must not make the server build meshes";
}

TEST(NetWants, MeshTopicOrItsPrefixWantsMesh) {
  EXPECT_EQ(wants({std::string(net::kTopicMesh)}), tm::kWantMesh);
  EXPECT_EQ(wants({std::string(net::kTopicMesh.substr(0, 1))}), tm::kWantMesh);
  EXPECT_EQ(wants({"", std::string(net::kTopicMesh)}) & tm::kWantMesh, tm::kWantMesh);
}

TEST(NetWants, ParticleTopicsByPrefix) {
  EXPECT_EQ(wants({std::string(net::kTopicParticles)}), tm::kWantPlain);
  EXPECT_EQ(wants({std::string(net::kTopicParticlesSpeed)}), tm::kWantSpeed);
  EXPECT_EQ(wants({"particles/"}), tm::kWantPlain | tm::kWantSpeed);
  EXPECT_EQ(wants({std::string(net::kTopicState)}), 0);
}

TEST(NetWants, CompactFormsOnlyWhenNamed) {
  // Each compact form and rate has its bit; a prefix asks for all it covers; an empty
  // subscription asks for none (an encoding each, like the mesh), the float32 ones still come.
  EXPECT_EQ(wants({net::compact_topic(false, 2)}), tm::want_compact(false, 1));
  EXPECT_EQ(wants({net::compact_topic(true, 8)}), tm::want_compact(true, 3));
  EXPECT_EQ(wants({"compact/"}), tm::kWantCompactAny | tm::kWantCompactMesh);
  EXPECT_EQ(wants({""}) & tm::kWantCompactAny, 0u);
  // The compact mesh likewise: only a subscription naming it, and not the float32 mesh's.
  EXPECT_EQ(wants({std::string(net::kTopicCompactMesh)}), tm::kWantCompactMesh);
  EXPECT_EQ(wants({""}) & tm::kWantCompactMesh, 0u);
  EXPECT_EQ(wants({std::string(net::kTopicMesh)}), tm::kWantMesh);
  EXPECT_EQ(wants({net::compact_topic(true, 1)}) & tm::kWantCompactMesh, 0u);
  EXPECT_EQ(wants({"particles/", net::compact_topic(false, 1)}),
            tm::kWantPlain | tm::kWantSpeed | tm::want_compact(false, 0));
}

}  // namespace
}  // namespace sph::server
