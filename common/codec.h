// The client side of the wire codec (proto/sph.proto): packed arrays, the consistency checks a
// subscriber runs on every frame, and parameter look-up in a State. It knows nothing of the
// simulation library; the server's encoders (simulation types into messages) are in
// server/wire_encode.h.
#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "sph.pb.h"

namespace sph::net {

// --- Packed arrays -------------------------------------------------------------------------------
// Arrays travel as little-endian packed bytes (float32 / uint32), ready for a GL buffer.

std::string pack_floats(std::span<const float> values);
void pack_floats(std::span<const float> values, std::string& out);

// Decodes `bytes` into `out`. Returns false (and leaves `out` empty) when the byte count is not
// `expected_count` * 4, or when expected_count is nullopt and the byte count is not a multiple
// of 4.
bool unpack_floats(std::string_view bytes, std::vector<float>& out,
                   std::optional<std::size_t> expected_count = std::nullopt);
bool unpack_uints(std::string_view bytes, std::vector<std::uint32_t>& out,
                  std::optional<std::size_t> expected_count = std::nullopt);

// An error message when the frame's arrays do not match its counts (or hold non-finite values),
// nullopt when it is consistent. Subscribers drop frames that fail these checks.
std::optional<std::string> check_particle_frame(const v1::ParticleFrame& frame);
std::optional<std::string> check_mesh_frame(const v1::MeshFrame& frame);

// One parameter of a State by name, nullptr when absent.
const v1::ParameterState* find_parameter(const v1::State& state, std::string_view name);

}  // namespace sph::net
