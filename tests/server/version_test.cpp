// Messages of another protocol version (common/topics.h, kProtocolVersion) are refused by the
// client with a message naming both versions, not read as if they were this version's: what an
// old client sees from a newer server's frames. The reverse, a command of another version sent
// to this server, is refused with VERSION_MISMATCH (command_handler_test, e2e_commands_test).
#include <gtest/gtest.h>

#include <chrono>
#include <thread>
#include <zmq_addon.hpp>

#include "client.h"
#include "topics.h"

namespace sph::net {
namespace {

void send(zmq::socket_t& pub, std::string_view topic, const google::protobuf::MessageLite& m) {
  std::array<zmq::message_t, 2> parts{zmq::message_t(topic.data(), topic.size()),
                                      zmq::message_t(m.SerializeAsString())};
  zmq::send_multipart(pub, parts);
}

v1::ParticleFrame frame_of_version(std::uint32_t version) {
  v1::ParticleFrame f;
  f.set_protocol_version(version);
  f.set_particle_count(1);
  const float xyz[3] = {0.1f, 0.2f, 0.3f};
  f.set_positions(std::string(reinterpret_cast<const char*>(xyz), sizeof xyz));
  return f;
}

TEST(ProtocolVersion, FramesOfAnotherVersionAreRefusedWithBothVersionsNamed) {
  zmq::context_t ctx;
  zmq::socket_t pub(ctx, zmq::socket_type::pub);
  pub.bind("inproc://version-test");
  Subscriber sub(ctx, "inproc://version-test", 100);
  sub.subscribe("");
  // Until the subscription has reached the publisher, frames of this version as a handshake.
  std::optional<Published> got;
  for (int i = 0; i < 200 && !got; ++i) {
    send(pub, kTopicParticles, frame_of_version(kProtocolVersion));
    got = sub.poll(std::chrono::milliseconds(10));
  }
  ASSERT_TRUE(got) << "no frame of this version came through: " << sub.last_drop_reason();
  while (sub.poll(std::chrono::milliseconds(50))) {
  }
  ASSERT_EQ(sub.dropped(), 0u);

  const std::uint32_t newer = kProtocolVersion + 1;
  const std::string expected = "protocol version " + std::to_string(newer) +
                               ", this client speaks " + std::to_string(kProtocolVersion);
  send(pub, kTopicParticles, frame_of_version(newer));
  EXPECT_FALSE(sub.poll(std::chrono::milliseconds(500)));
  EXPECT_EQ(sub.dropped(), 1u);
  EXPECT_NE(sub.last_drop_reason().find(expected), std::string::npos) << sub.last_drop_reason();
  EXPECT_NE(sub.last_drop_reason().find(kTopicParticles), std::string::npos);

  v1::MeshFrame mesh;
  mesh.set_protocol_version(newer);
  send(pub, kTopicMesh, mesh);
  EXPECT_FALSE(sub.poll(std::chrono::milliseconds(500)));
  EXPECT_EQ(sub.dropped(), 2u);
  EXPECT_NE(sub.last_drop_reason().find(expected), std::string::npos) << sub.last_drop_reason();

  v1::State state;
  state.set_protocol_version(0);  // a sender that names no version at all
  send(pub, kTopicState, state);
  EXPECT_FALSE(sub.poll(std::chrono::milliseconds(500)));
  EXPECT_EQ(sub.dropped(), 3u);
  EXPECT_NE(sub.last_drop_reason().find("protocol version 0"), std::string::npos)
      << sub.last_drop_reason();

  // And this version's frames still come through afterwards.
  send(pub, kTopicParticles, frame_of_version(kProtocolVersion));
  EXPECT_TRUE(sub.poll(std::chrono::milliseconds(500)));
}

}  // namespace
}  // namespace sph::net
