// Names shared by the server and every client: publish topics, default endpoints and the protocol
// version. The wire format itself is proto/sph.proto.
#pragma once

#include <cstdint>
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

// Defaults: loopback only. Serving other machines is an explicit server option.
inline constexpr std::string_view kDefaultPubEndpoint = "tcp://127.0.0.1:5570";
inline constexpr std::string_view kDefaultCmdEndpoint = "tcp://127.0.0.1:5571";

}  // namespace sph::net
