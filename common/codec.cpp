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

void fill_parameters(const Parameters& requested, const Parameters& in_effect, v1::State& state) {
  state.clear_parameters();
  for (const ParameterInfo& info : parameter_table()) {
    v1::ParameterState* p = state.add_parameters();
    p->set_name(std::string(info.name));
    p->set_unit(std::string(info.unit));
    p->set_description(std::string(info.description));
    p->set_kind(std::string(to_string(info.kind)));
    p->set_min(info.min);
    p->set_max(info.max);
    p->set_default_value(info.default_value);
    p->set_needs_restart(info.needs_restart);
    for (std::string_view choice : info.choices) p->add_choices(std::string(choice));
    const double want = requested.*info.field;
    const double have = info.needs_restart ? in_effect.*info.field : want;
    p->set_value(have);
    if (want != have) {
      p->set_has_pending(true);
      p->set_pending_value(want);
    }
  }
}

namespace {
Parameters parameters_from(const v1::State& state, bool with_pending) {
  Parameters out;
  for (const v1::ParameterState& p : state.parameters()) {
    const ParameterInfo* info = sph::find_parameter(p.name());
    if (!info) continue;  // a newer server's parameter: nothing to map it to
    out.*info->field = (with_pending && p.has_pending()) ? p.pending_value() : p.value();
  }
  return out;
}
}  // namespace

Parameters parameters_in_effect(const v1::State& state) {
  return parameters_from(state, false);
}
Parameters parameters_requested(const v1::State& state) {
  return parameters_from(state, true);
}

const v1::ParameterState* find_parameter(const v1::State& state, std::string_view name) {
  for (const v1::ParameterState& p : state.parameters())
    if (p.name() == name) return &p;
  return nullptr;
}

namespace {
template <typename MapT>
std::optional<std::string> apply_map(const MapT& values, Parameters& params) {
  if (values.empty()) return std::string("no parameter values given");
  Parameters next = params;
  for (const auto& [name, value] : values) {
    if (auto err = check_parameter(name, value)) return err;
    next.*sph::find_parameter(name)->field = value;
  }
  params = next;
  return std::nullopt;
}
}  // namespace

std::optional<std::string> apply_values(const std::map<std::string, double>& values,
                                        Parameters& params) {
  return apply_map(values, params);
}

std::optional<std::string> apply_values(const google::protobuf::Map<std::string, double>& values,
                                        Parameters& params) {
  // protobuf maps iterate in an unspecified order; sort so the first error named is stable.
  return apply_map(std::map<std::string, double>(values.begin(), values.end()), params);
}

void fill_stats(const StepStats& stats, v1::StepStats& out) {
  out.set_update_ms(stats.wall_ms);
  out.set_dt(stats.dt);
  out.set_substeps(static_cast<std::uint32_t>(stats.substeps));
  out.set_density_error_mean(stats.density_error_mean);
  out.set_density_error_max(stats.density_error_max);
  out.set_max_speed(stats.max_speed);
  out.set_kinetic_energy(stats.kinetic_energy);
  out.set_particles_outside(static_cast<std::uint32_t>(stats.particles_outside));
  out.set_guard_events(stats.guard_events);
  out.set_solver(std::string(choice_name(*find_parameter("solver"), stats.solver)));
  out.set_density_iterations(static_cast<std::uint32_t>(stats.density_iterations));
  out.set_divergence_iterations(static_cast<std::uint32_t>(stats.divergence_iterations));
  out.set_solver_density_error(stats.solver_density_error);
  out.set_solver_divergence_error(stats.solver_divergence_error);
  out.set_iteration_cap_hits(static_cast<std::uint32_t>(stats.iteration_cap_hits));
  auto& stages = *out.mutable_stage_ms();
  stages.clear();
  for (int i = 0; i < kStageCount; ++i)
    if (stats.stage_ran[i])
      stages[std::string(to_string(static_cast<Stage>(i)))] = stats.stage_ms[i];
}

void fill_mesh(const SurfaceMesh& mesh, v1::MeshFrame& out) {
  out.set_vertex_count(static_cast<std::uint32_t>(mesh.vertex_count()));
  out.set_triangle_count(static_cast<std::uint32_t>(mesh.triangle_count()));
  pack_floats(mesh.vertices, *out.mutable_vertices());
  pack_floats(mesh.normals, *out.mutable_normals());
  out.mutable_indices()->assign(reinterpret_cast<const char*>(mesh.indices.data()),
                                mesh.indices.size() * sizeof(std::uint32_t));
}

bool decode_mesh(const v1::MeshFrame& frame, SurfaceMesh& mesh) {
  mesh.clear();
  if (check_mesh_frame(frame)) return false;
  unpack_floats(frame.vertices(), mesh.vertices);
  unpack_floats(frame.normals(), mesh.normals);
  unpack_uints(frame.indices(), mesh.indices);
  return true;
}

void fill_orientation(const Eigen::Quaternionf& q, google::protobuf::RepeatedField<float>& out) {
  out.Clear();
  out.Add(q.w());
  out.Add(q.x());
  out.Add(q.y());
  out.Add(q.z());
}

}  // namespace sph::net
