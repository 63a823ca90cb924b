#include "codec.h"

#include <bit>
#include <cmath>
#include <cstring>

#include "topics.h"

namespace sph::net {

// The wire is little-endian; on a little-endian host a memcpy is the whole codec.
static_assert(std::endian::native == std::endian::little,
              "the wire codec assumes a little-endian host");

namespace {

template <typename T>
bool unpack(std::string_view bytes, std::vector<T>& out, std::optional<std::size_t> expected) {
  out.clear();
  if (bytes.size() % sizeof(T) != 0) return false;
  const std::size_t n = bytes.size() / sizeof(T);
  if (expected && *expected != n) return false;
  out.resize(n);
  if (n) std::memcpy(out.data(), bytes.data(), bytes.size());
  return true;
}

bool all_finite(std::string_view bytes) {
  const std::size_t n = bytes.size() / sizeof(float);
  for (std::size_t i = 0; i < n; ++i) {
    float v;
    std::memcpy(&v, bytes.data() + i * sizeof(float), sizeof v);
    if (!std::isfinite(v)) return false;
  }
  return true;
}

std::string count_mismatch(std::string_view what, std::size_t bytes, std::size_t expected) {
  return std::string(what) + " holds " + std::to_string(bytes) + " bytes, expected " +
         std::to_string(expected);
}

}  // namespace

std::string pack_floats(std::span<const float> values) {
  std::string out;
  pack_floats(values, out);
  return out;
}

void pack_floats(std::span<const float> values, std::string& out) {
  out.assign(reinterpret_cast<const char*>(values.data()), values.size_bytes());
}

bool unpack_floats(std::string_view bytes, std::vector<float>& out,
                   std::optional<std::size_t> expected_count) {
  return unpack(bytes, out, expected_count);
}

bool unpack_uints(std::string_view bytes, std::vector<std::uint32_t>& out,
                  std::optional<std::size_t> expected_count) {
  return unpack(bytes, out, expected_count);
}

std::optional<std::string> check_particle_frame(const v1::ParticleFrame& frame) {
  const std::size_t n = frame.particle_count();
  if (frame.positions().size() != n * 12)
    return count_mismatch("positions", frame.positions().size(), n * 12);
  if (!frame.speed().empty() && frame.speed().size() != n * 4)
    return count_mismatch("speed", frame.speed().size(), n * 4);
  if (!all_finite(frame.positions())) return std::string("positions hold a non-finite value");
  return std::nullopt;
}

std::optional<std::string> check_mesh_frame(const v1::MeshFrame& frame) {
  const std::size_t nv = frame.vertex_count(), nt = frame.triangle_count();
  if (frame.vertices().size() != nv * 12)
    return count_mismatch("vertices", frame.vertices().size(), nv * 12);
  if (frame.normals().size() != nv * 12)
    return count_mismatch("normals", frame.normals().size(), nv * 12);
  if (frame.indices().size() != nt * 12)
    return count_mismatch("indices", frame.indices().size(), nt * 12);
  for (std::size_t i = 0; i < nt * 3; ++i) {
    std::uint32_t index;
    std::memcpy(&index, frame.indices().data() + i * 4, 4);
    if (index >= nv) return "index " + std::to_string(index) + " beyond the vertex count";
  }
  return std::nullopt;
}

const v1::ParameterState* find_parameter(const v1::State& state, std::string_view name) {
  for (const v1::ParameterState& p : state.parameters())
    if (p.name() == name) return &p;
  return nullptr;
}

}  // namespace sph::net
