// Names shared by the server and every client: publish topics, default endpoints and the protocol
// version. The wire format itself is proto/sph.proto.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <string_view>

namespace sph::net {

// Bump when a change to proto/sph.proto breaks old clients. Commands with another version get a
// VERSION_MISMATCH reply.
inline constexpr std::uint32_t kProtocolVersion = 1;

// Publish topics. ZeroMQ matches subscriptions by prefix, so a subscription to "particles/" gets
// both particle topics and an empty subscription gets everything. The server builds meshes only
// for a subscription that names the mesh topic (a non-empty prefix of it); an empty subscription
// alone does not make it build them.
inline constexpr std::string_view kTopicParticles = "particles/plain";       // positions only
inline constexpr std::string_view kTopicParticlesSpeed = "particles/speed";  // + speed
inline constexpr std::string_view kTopicMesh = "mesh";
inline constexpr std::string_view kTopicState = "state";

// Compact particle frames (CompactParticleFrame, common/compact_codec.h), one topic per form and
// rate: "compact/plain/N" and "compact/speed/N" carry every Nth published frame. A viewer on a slow
// link picks a larger N. No topic is a prefix of another, so each subscription gets one stream;
// the topics sit outside "particles/" so that subscribers to that prefix get what they always did.
// The server reports the version it publishes in State.compact_format_version (0: none).
inline constexpr std::uint32_t kCompactFormatVersion = 1;
inline constexpr std::string_view kTopicCompactPrefix = "compact/";
inline constexpr std::array<int, 4> kCompactDividers = {1, 2, 4, 8};

// Compact meshes (CompactMeshFrame): one topic, at the mesh rate; State.compact_mesh_format_version
// names the version (0 from a server without them, which a viewer then asks for "mesh").
inline constexpr std::uint32_t kCompactMeshFormatVersion = 1;
inline constexpr std::string_view kTopicCompactMesh = "compact/mesh";

inline std::string compact_topic(bool speed, int divider) {
  return std::string(kTopicCompactPrefix) + (speed ? "speed/" : "plain/") + std::to_string(divider);
}

// The form and divider of a compact topic; false for any other topic.
inline bool parse_compact_topic(std::string_view topic, bool& speed, int& divider) {
  for (bool s : {false, true})
    for (int d : kCompactDividers)
      if (topic == compact_topic(s, d)) {
        speed = s;
        divider = d;
        return true;
      }
  return false;
}

// Defaults: loopback only. Serving other machines is an explicit server option.
inline constexpr std::string_view kDefaultPubEndpoint = "tcp://127.0.0.1:5570";
inline constexpr std::string_view kDefaultCmdEndpoint = "tcp://127.0.0.1:5571";

}  // namespace sph::net
