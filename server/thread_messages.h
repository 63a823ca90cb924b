// The messages between the server's two threads, over an inproc PAIR socket pair. The network
// thread owns the client-facing sockets; the simulation thread owns the simulation. Every message
// is multipart, its first frame one of these tags.
#pragma once

#include <array>
#include <cstdint>
#include <cstring>
#include <string_view>
#include <utility>
#include <zmq.hpp>
#include <zmq_addon.hpp>

namespace sph::server::thread_msg {

inline constexpr std::string_view kCommand = "cmd";  // net -> sim: [cmd][ticket][Command]
inline constexpr std::string_view kWants = "wants";  // net -> sim: [wants][uint32 bits]
inline constexpr std::string_view kPublish = "pub";  // sim -> net: [pub][topic][body]
inline constexpr std::string_view kReply = "reply";  // sim -> net: [reply][ticket][Reply]
// sim -> net: [snap][State]: the latest state, at most at the publish rate, so that the network
// thread answers get_state at once even while a long step runs.
inline constexpr std::string_view kSnapshot = "snap";
// sim -> net: [gen][uint64]: the scene generation (SimState::generation) after a restart or a new
// scene, sent before the State that announces it.
inline constexpr std::string_view kGeneration = "gen";
// mesh worker -> net, on the worker's own pair: [wpub][uint64 generation][topic][body]. The
// network thread drops it when its generation is older than the latest kGeneration it has seen,
// so nothing built from a snapshot of an old scene follows the State of the new one.
inline constexpr std::string_view kWorkerPublish = "wpub";

// What the subscribers want, from the publish socket's subscription events: the float32 forms,
// the mesh, each compact form at each rate divider (net::kCompactDividers, in order) and the
// compact mesh.
enum WantBits : std::uint32_t { kWantPlain = 1, kWantSpeed = 2, kWantMesh = 4 };
inline constexpr int kCompactFirstBit = 3;
inline constexpr std::uint32_t want_compact(bool speed, std::size_t divider_index) {
  return 1u << (kCompactFirstBit + (speed ? 4 : 0) + divider_index);
}
inline constexpr std::uint32_t kWantCompactAny = 0xffu << kCompactFirstBit;
inline constexpr std::uint32_t kWantCompactMesh = 1u << (kCompactFirstBit + 8);  // "compact/mesh"
inline constexpr std::uint32_t kWantAnyMesh = kWantMesh | kWantCompactMesh;

inline zmq::message_t pack_u32(std::uint32_t value) {
  return zmq::message_t(&value, sizeof value);
}
inline bool unpack_u32(const zmq::message_t& m, std::uint32_t& value) {
  if (m.size() != sizeof value) return false;
  std::memcpy(&value, m.data(), sizeof value);
  return true;
}

// Sends [tag][parts...] on the thread pair: the one place the tag frame is built.
template <typename... Parts>
void send(zmq::socket_ref pair, std::string_view tag, Parts&&... parts) {
  std::array<zmq::message_t, 1 + sizeof...(Parts)> frames{zmq::message_t(tag.data(), tag.size()),
                                                          std::forward<Parts>(parts)...};
  zmq::send_multipart(pair, frames);
}

inline zmq::message_t pack_u64(std::uint64_t value) {
  return zmq::message_t(&value, sizeof value);
}
inline bool unpack_u64(const zmq::message_t& m, std::uint64_t& value) {
  if (m.size() != sizeof value) return false;
  std::memcpy(&value, m.data(), sizeof value);
  return true;
}

}  // namespace sph::server::thread_msg
