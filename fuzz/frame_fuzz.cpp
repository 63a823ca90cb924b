// Fuzz target: what a viewer or sphctl receives on the publish socket, decoded the way
// common/client.cpp does it: parse the body for its topic, check its arrays against its counts,
// then unpack them. A server (or whoever answers on its address) is untrusted input too.
//
// Input layout: the first byte picks the topic (particles, particles with speed, mesh, state); the
// rest is the message body. Invariant beyond "no crash": a frame the checks accept unpacks to
// exactly the counts it announces.
#include <vector>

#include "wire_encode.h"
#include "fuzz_target.h"
#include "sph/surface_mesh.h"

namespace {

using sph::fuzz::require;

void particles(const std::uint8_t* data, std::size_t size) {
  sph::v1::ParticleFrame frame;
  if (!frame.ParseFromArray(data, static_cast<int>(size))) return;
  if (sph::net::check_particle_frame(frame)) return;  // refused with a reason: fine
  std::vector<float> positions;
  require(sph::net::unpack_floats(frame.positions(), positions,
                                  3 * std::size_t{frame.particle_count()}),
          "accepted particle frame does not unpack");
  if (!frame.speed().empty()) {
    std::vector<float> speed;
    require(sph::net::unpack_floats(frame.speed(), speed, frame.particle_count()),
            "accepted particle frame's speed does not unpack");
  }
}

void mesh(const std::uint8_t* data, std::size_t size) {
  sph::v1::MeshFrame frame;
  if (!frame.ParseFromArray(data, static_cast<int>(size))) return;
  const bool accepted = !sph::net::check_mesh_frame(frame);
  sph::SurfaceMesh decoded;
  const bool decodes = sph::net::decode_mesh(frame, decoded);
  if (accepted) require(decodes, "accepted mesh frame does not decode");
}

void state(const std::uint8_t* data, std::size_t size) {
  sph::v1::State message;
  if (!message.ParseFromArray(data, static_cast<int>(size))) return;
  // What the viewer builds its sliders from.
  (void)sph::net::parameters_in_effect(message);
  (void)sph::net::parameters_requested(message);
  for (const auto& p : message.parameters()) (void)sph::net::find_parameter(message, p.name());
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  const std::uint8_t* body = data + 1;
  const std::size_t body_size = size - 1;
  switch (data[0] % 3) {
    case 0:
      particles(body, body_size);
      break;
    case 1:
      mesh(body, body_size);
      break;
    default:
      state(body, body_size);
      break;
  }
  return 0;
}
