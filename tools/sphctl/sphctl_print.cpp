#include "sphctl_print.h"

#include <google/protobuf/util/json_util.h>

#include <iomanip>
#include <sstream>

namespace sphctl {

std::string to_json(const google::protobuf::Message& message) {
  google::protobuf::util::JsonPrintOptions options;
  options.preserve_proto_field_names = true;
  options.always_print_primitive_fields = true;
  std::string out;
  auto status = google::protobuf::util::MessageToJsonString(message, &out, options);
  if (!status.ok()) return "{\"error\": \"cannot print as JSON\"}";
  return out;
}

std::string state_text(const sph::v1::State& s) {
  std::ostringstream out;
  out << "scene " << s.scene_name() << "  revision " << s.revision() << "  "
      << (s.paused() ? "paused" : "running") << "  frame " << s.frame() << "  t " << s.sim_time()
      << " s  particles " << s.particle_count() << "\n";
  for (const auto& p : s.parameters()) {
    out << "  " << std::left << std::setw(24) << p.name() << std::right << std::setw(12)
        << p.value();
    if (p.value() >= 0 && p.value() < p.choices_size())
      out << " (" << p.choices(static_cast<int>(p.value())) << ")";
    if (!p.unit().empty()) out << " " << p.unit();
    out << "  [" << p.min() << ", " << p.max() << "]";
    if (p.needs_restart()) out << " (restart)";
    // The pressure solvers it acts in (none listed: every solver).
    for (int i = 0; i < p.solvers_size(); ++i)
      out << (i == 0 ? "  solver " : ", ") << p.solvers(i)
          << (i + 1 == p.solvers_size() ? " only" : "");
    if (p.has_pending()) out << "  pending " << p.pending_value() << " at restart";
    out << "\n";
  }
  return out.str();
}

namespace {
std::string triple(const google::protobuf::RepeatedField<float>& v) {
  std::ostringstream out;
  out << std::fixed << std::setprecision(3);
  for (int i = 0; i < v.size(); ++i) out << (i ? "," : "") << v[i];
  return v.empty() ? "-" : out.str();
}

std::string sizes(const sph::v1::BodyShape& b) {
  std::ostringstream out;
  if (b.shape() == "box") out << "half_extents " << triple(b.half_extents());
  if (b.shape() == "sphere" || b.shape() == "capsule") out << "radius " << b.radius();
  if (b.shape() == "capsule") out << " half_length " << b.half_length();
  if (b.shape() == "mesh") out << b.mesh_name() << " (" << b.triangle_count() << " triangles)";
  if (b.scale() != 1) out << " scale " << b.scale();
  if (b.density() > 0) out << " density " << b.density();
  return out.str();
}
}  // namespace

std::string bodies_text(const sph::v1::State& s) {
  std::ostringstream out;
  if (s.bodies().empty()) return "no bodies\n";
  out << std::left << std::setw(5) << "id" << std::setw(9) << "shape" << std::setw(11) << "kind"
      << std::setw(22) << "position (m)" << std::setw(22) << "velocity (m/s)"
      << "size (m)\n";
  for (const auto& b : s.bodies())
    out << std::left << std::setw(5) << b.id() << std::setw(9) << b.shape() << std::setw(11)
        << b.kind() << std::setw(22) << triple(b.pose().position()) << std::setw(22)
        << triple(b.pose().velocity()) << sizes(b) << "\n";
  return out.str();
}

std::string bodies_json(const sph::v1::State& s) {
  std::string out = "[";
  for (int i = 0; i < s.bodies_size(); ++i) {
    sph::v1::BodyShape b = s.bodies(i);
    b.clear_vertices();
    b.clear_indices();
    out += (i ? "," : "") + to_json(b);
  }
  return out + "]";
}

std::string frame_line(const sph::net::Published& msg, std::size_t body_bytes, bool json) {
  std::ostringstream out;
  if (const auto* f = msg.particles()) {
    if (json) {
      sph::v1::ParticleFrame copy = *f;
      copy.clear_positions();
      copy.clear_speed();
      out << "{\"topic\":\"" << msg.topic << "\",\"bytes\":" << body_bytes
          << ",\"frame\":" << to_json(copy) << "}";
    } else {
      const auto& st = f->stats();
      out << msg.topic << " frame " << f->frame() << " t " << f->sim_time() << " particles "
          << f->particle_count() << " revision " << f->revision() << " bytes " << body_bytes
          << " step_ms " << st.update_ms() << " dt " << st.dt() << " substeps " << st.substeps()
          << " steps/s " << st.steps_per_second() << " max_speed " << st.max_speed()
          << " density_error_max " << st.density_error_max() << " mesh_ms " << st.mesh_ms();
      if (f->bodies_size() > 0)
        out << " bodies " << f->bodies_size() << " fluid_inside_bodies " << st.fluid_inside_bodies()
            << " body_corrections " << st.body_corrections();
    }
  } else if (const auto* m = msg.mesh()) {
    if (json) {
      sph::v1::MeshFrame copy = *m;
      copy.clear_vertices();
      copy.clear_normals();
      copy.clear_indices();
      out << "{\"topic\":\"mesh\",\"bytes\":" << body_bytes << ",\"mesh\":" << to_json(copy) << "}";
    } else {
      out << "mesh frame " << m->frame() << " t " << m->sim_time() << " vertices "
          << m->vertex_count() << " triangles " << m->triangle_count() << " mesh_ms "
          << m->mesh_ms() << " bytes " << body_bytes;
    }
  } else if (const auto* s = msg.state()) {
    if (json)
      out << "{\"topic\":\"state\",\"bytes\":" << body_bytes << ",\"state\":" << to_json(*s) << "}";
    else
      out << "state revision " << s->revision() << " " << (s->paused() ? "paused" : "running")
          << " scene " << s->scene_name() << " particles " << s->particle_count();
  }
  return out.str();
}

}  // namespace sphctl
