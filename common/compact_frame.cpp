#include "compact_frame.h"

#include <limits>
#include <vector>

#include "topics.h"

namespace sph::net {

BoxFrame box_of(const google::protobuf::RepeatedField<float>& size,
                const google::protobuf::RepeatedField<float>& orientation) {
  BoxFrame box;
  if (size.size() == 3)
    for (int k = 0; k < 3; ++k) box.size[k] = size[k];
  if (orientation.size() == 4)
    for (int k = 0; k < 4; ++k) box.orientation[k] = orientation[k];
  return box;
}

void compact_header(const v1::ParticleFrame& plain, v1::CompactParticleFrame& out) {
  out.Clear();
  out.set_format_version(kCompactFormatVersion);
  out.set_frame(plain.frame());
  out.set_sim_time(plain.sim_time());
  out.set_particle_count(plain.particle_count());
  *out.mutable_orientation() = plain.orientation();
  *out.mutable_box_size() = plain.box_size();
  out.set_particle_radius(plain.particle_radius());
  *out.mutable_stats() = plain.stats();
  out.set_revision(plain.revision());
  out.set_sequence(plain.sequence());
  *out.mutable_bodies() = plain.bodies();
}

float encode_compact_positions(std::span<const float> xyz, float spacing,
                               v1::CompactParticleFrame& out) {
  const BoxFrame box = box_of(out.box_size(), out.orientation());
  const float step = position_step(box, spacing);
  out.set_position_step(step);
  *out.mutable_positions() = encode_positions(xyz, box, step);
  return step;
}

void encode_compact_speeds(std::span<const float> speed, v1::CompactParticleFrame& out) {
  float max_speed = 0;
  *out.mutable_speed() = encode_speeds(speed, max_speed);
  out.set_speed_max(max_speed);
}

void encode_compact_mesh(std::span<const float> vertices, std::span<const float> normals,
                         std::span<const std::uint32_t> indices, float grid_spacing,
                         v1::CompactMeshFrame& out) {
  out.set_format_version(kCompactMeshFormatVersion);
  out.set_vertex_count(static_cast<std::uint32_t>(vertices.size() / 3));
  out.set_triangle_count(static_cast<std::uint32_t>(indices.size() / 3));
  const BoxFrame box = box_of(out.box_size(), out.orientation());
  const float step = position_step(box, grid_spacing);
  out.set_vertex_step(step);
  *out.mutable_vertices() = encode_positions(vertices, box, step);
  *out.mutable_normals() = encode_normals(normals);
  *out.mutable_indices() = encode_indices(indices);
}

std::optional<std::string> decode_compact_mesh(const v1::CompactMeshFrame& in, v1::MeshFrame& out) {
  out.Clear();
  if (in.format_version() != kCompactMeshFormatVersion)
    return "compact mesh format version " + std::to_string(in.format_version()) +
           ", this client reads version " + std::to_string(kCompactMeshFormatVersion) +
           " (update the client or the server so that they match)";
  if (in.box_size_size() != 3) return std::string("compact mesh without its box size");
  const std::size_t nv = in.vertex_count(), nt = in.triangle_count();
  const BoxFrame box = box_of(in.box_size(), in.orientation());
  std::vector<float> values;
  if (auto err = decode_positions(in.vertices(), nv, box, in.vertex_step(), values, "vertices"))
    return "mesh " + *err;
  out.mutable_vertices()->assign(reinterpret_cast<const char*>(values.data()),
                                 values.size() * sizeof(float));
  const auto fail = [&](std::string err) -> std::optional<std::string> {
    out.Clear();
    return "mesh " + err;
  };
  if (auto err = decode_normals(in.normals(), nv, values)) return fail(*err);
  out.mutable_normals()->assign(reinterpret_cast<const char*>(values.data()),
                                values.size() * sizeof(float));
  std::vector<std::uint32_t> indices;
  if (nt > std::numeric_limits<std::size_t>::max() / 3) return fail("triangle count too large");
  if (auto err = decode_indices(in.indices(), 3 * nt, nv, indices)) return fail(*err);
  out.mutable_indices()->assign(reinterpret_cast<const char*>(indices.data()),
                                indices.size() * sizeof(std::uint32_t));
  out.set_protocol_version(kProtocolVersion);
  out.set_frame(in.frame());
  out.set_sim_time(in.sim_time());
  out.set_vertex_count(in.vertex_count());
  out.set_triangle_count(in.triangle_count());
  *out.mutable_orientation() = in.orientation();
  out.set_mesh_ms(in.mesh_ms());
  return std::nullopt;
}

std::optional<std::string> decode_compact_frame(const v1::CompactParticleFrame& in,
                                                v1::ParticleFrame& out) {
  out.Clear();
  if (in.format_version() != kCompactFormatVersion)
    return "compact frame format version " + std::to_string(in.format_version()) +
           ", this client reads version " + std::to_string(kCompactFormatVersion) +
           " (update the client or the server so that they match)";
  if (in.box_size_size() != 3) return std::string("compact frame without its box size");
  const std::size_t n = in.particle_count();
  const BoxFrame box = box_of(in.box_size(), in.orientation());
  std::vector<float> values;
  if (auto err = decode_positions(in.positions(), n, box, in.position_step(), values)) return err;
  out.mutable_positions()->assign(reinterpret_cast<const char*>(values.data()),
                                  values.size() * sizeof(float));
  if (!in.speed().empty()) {
    if (auto err = decode_speeds(in.speed(), n, in.speed_max(), values)) {
      out.Clear();
      return err;
    }
    out.mutable_speed()->assign(reinterpret_cast<const char*>(values.data()),
                                values.size() * sizeof(float));
  }
  out.set_protocol_version(kProtocolVersion);
  out.set_frame(in.frame());
  out.set_sim_time(in.sim_time());
  out.set_particle_count(in.particle_count());
  *out.mutable_orientation() = in.orientation();
  *out.mutable_box_size() = in.box_size();
  out.set_particle_radius(in.particle_radius());
  *out.mutable_stats() = in.stats();
  *out.mutable_bodies() = in.bodies();
  out.set_revision(in.revision());
  out.set_sequence(in.sequence());
  return std::nullopt;
}

}  // namespace sph::net
