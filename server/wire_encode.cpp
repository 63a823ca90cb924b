#include "wire_encode.h"

#include <cstring>
#include <filesystem>
#include <span>

namespace sph::net {

namespace {
template <typename Values>
void add_parameters(std::span<const ParameterEntry<Values>> table, const Values& requested,
                    const Values& in_effect, v1::State& state) {
  for (const ParameterEntry<Values>& info : table) {
    v1::ParameterState* p = state.add_parameters();
    p->set_name(std::string(info.name));
    p->set_unit(std::string(info.unit));
    p->set_description(std::string(info.description));
    p->set_kind(std::string(to_string(info.kind)));
    p->set_min(info.min);
    p->set_max(info.max);
    p->set_default_value(info.default_value);
    p->set_needs_restart(info.needs_restart);
    for (std::string_view choice : parameter_choices(info.name))
      p->add_choices(std::string(choice));
    for (std::string_view solver : info.solvers) p->add_solvers(std::string(solver));
    const double want = requested.*info.field;
    const double have = info.needs_restart ? in_effect.*info.field : want;
    p->set_value(have);
    if (want != have) {
      p->set_has_pending(true);
      p->set_pending_value(want);
    }
  }
}
}  // namespace

void fill_parameters(const Parameters& requested, const Parameters& in_effect,
                     const server::ServerParameters& server, v1::State& state) {
  state.clear_parameters();
  add_parameters(parameter_table(), requested, in_effect, state);
  add_parameters(server::server_parameter_table(), server, server, state);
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

std::optional<std::string> apply_values(const google::protobuf::Map<std::string, double>& values,
                                        Parameters& sim, server::ServerParameters& server) {
  // protobuf maps iterate in an unspecified order; sorted, the first error named is stable.
  return server::apply_values(std::map<std::string, double>(values.begin(), values.end()), sim,
                              server);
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
  out.set_solver(std::string(choice_name("solver", stats.solver)));
  out.set_density_iterations(static_cast<std::uint32_t>(stats.density_iterations));
  out.set_divergence_iterations(static_cast<std::uint32_t>(stats.divergence_iterations));
  out.set_solver_density_error(stats.solver_density_error);
  out.set_solver_divergence_error(stats.solver_divergence_error);
  out.set_iteration_cap_hits(static_cast<std::uint32_t>(stats.iteration_cap_hits));
  out.set_fluid_inside_bodies(static_cast<std::uint32_t>(stats.body_inside));
  out.set_body_corrections(static_cast<std::uint32_t>(stats.body_corrections));
  out.set_body_penetration_max(stats.body_penetration_max);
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

void fill_body_shape(const BodyState& body, v1::BodyShape& out) {
  const BodyDesc& d = body.desc;
  out.Clear();
  out.set_id(body.id);
  out.set_shape(std::string(to_string(d.shape)));
  out.set_kind(std::string(to_string(d.kind)));
  out.set_scale(d.scale);
  out.set_density(d.density.value_or(0.0f));
  switch (d.shape) {
    case BodyShape::box:
      for (int k = 0; k < 3; ++k) out.add_half_extents(d.half_extents[k]);
      break;
    case BodyShape::capsule:
      out.set_half_length(d.half_length);
      [[fallthrough]];
    case BodyShape::sphere:
      out.set_radius(d.radius);
      break;
    case BodyShape::mesh:
      // The file's name only: the server's folders are none of a client's business.
      out.set_mesh_name(std::filesystem::path(d.mesh_path).filename().string());
      if (d.mesh) {
        // Vector3f is packed (12 bytes) and the triangles are three uint32 each: the wire layout.
        const TriangleMesh& m = *d.mesh;
        out.set_vertex_count(static_cast<std::uint32_t>(m.vertices.size()));
        out.set_triangle_count(static_cast<std::uint32_t>(m.triangles.size()));
        out.mutable_vertices()->assign(reinterpret_cast<const char*>(m.vertices.data()),
                                       m.vertices.size() * 3 * sizeof(float));
        out.mutable_indices()->assign(reinterpret_cast<const char*>(m.triangles.data()),
                                      m.triangles.size() * 3 * sizeof(std::uint32_t));
      }
      break;
  }
}

void fill_body_pose(const BodyState& body, v1::BodyPose& out) {
  out.Clear();
  out.set_id(body.id);
  for (int k = 0; k < 3; ++k) out.add_position(body.position[k]);
  fill_orientation(body.orientation, *out.mutable_orientation());
  for (int k = 0; k < 3; ++k) out.add_velocity(body.velocity[k]);
  for (int k = 0; k < 3; ++k) out.add_angular_velocity(body.angular_velocity[k]);
}

}  // namespace sph::net
