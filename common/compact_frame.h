// CompactParticleFrame <-> ParticleFrame (proto/sph.proto), on top of the array codec in
// common/compact_codec.h. Only generated message types and plain arrays: the server encodes with
// it, every client decodes with it.
#pragma once

#include <optional>
#include <span>
#include <string>

#include "compact_codec.h"
#include "sph.pb.h"

namespace sph::net {

// The box as a frame reports it (size [1, 1, 1] and identity when the fields are absent).
BoxFrame box_of(const google::protobuf::RepeatedField<float>& size,
                const google::protobuf::RepeatedField<float>& orientation);

// Everything but the arrays, copied from a float32 frame (its positions and speed are not read).
void compact_header(const v1::ParticleFrame& plain, v1::CompactParticleFrame& out);

// Encodes positions (3n floats, world frame) into `out`, whose header (box, orientation) is set,
// with the grid step position_step(box, spacing). Returns the step used.
float encode_compact_positions(std::span<const float> xyz, float spacing,
                               v1::CompactParticleFrame& out);
void encode_compact_speeds(std::span<const float> speed, v1::CompactParticleFrame& out);

// A mesh into `out`, whose header (frame, time, box, orientation, mesh_ms) the caller sets first:
// vertices on the grid position_step(box, grid_spacing), normals octahedral, indices delta-coded.
void encode_compact_mesh(std::span<const float> vertices, std::span<const float> normals,
                         std::span<const std::uint32_t> indices, float grid_spacing,
                         v1::CompactMeshFrame& out);
// Decodes into a float32 MeshFrame; returns what was wrong (another format version, a corrupt or
// truncated array, an index naming no vertex) and leaves `out` cleared.
std::optional<std::string> decode_compact_mesh(const v1::CompactMeshFrame& in, v1::MeshFrame& out);

// Decodes into a float32 frame (positions, and speed when the frame has it). Returns what was
// wrong (another format version, a corrupt or truncated array, counts that do not match) and
// leaves `out` cleared.
std::optional<std::string> decode_compact_frame(const v1::CompactParticleFrame& in,
                                                v1::ParticleFrame& out);

}  // namespace sph::net
