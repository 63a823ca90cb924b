#include "scene_loader.h"

#include <google/protobuf/struct.pb.h>
#include <google/protobuf/util/json_util.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <sstream>

#include "scene.pb.h"
#include "sph/mesh_io.h"

namespace sph {
namespace {

std::string describe(const google::protobuf::RepeatedField<double>& values) {
  std::ostringstream out;
  out << "[";
  for (int i = 0; i < values.size(); ++i) out << (i ? ", " : "") << values[i];
  out << "]";
  return out.str();
}

// A 3-vector field: absent keeps `fallback`; otherwise exactly three finite numbers.
Eigen::Vector3f vec3(const google::protobuf::RepeatedField<double>& values,
                     const std::string& field, const Eigen::Vector3f& fallback) {
  if (values.empty()) return fallback;
  if (values.size() != 3)
    throw SceneError(field + ": expected 3 numbers [x, y, z], got " +
                     std::to_string(values.size()) + " " + describe(values));
  for (double v : values)
    if (!std::isfinite(v)) throw SceneError(field + ": not a finite number in " + describe(values));
  return {static_cast<float>(values[0]), static_cast<float>(values[1]),
          static_cast<float>(values[2])};
}

std::string str(const Eigen::Vector3f& v) {
  std::ostringstream out;
  out << "[" << v.x() << ", " << v.y() << ", " << v.z() << "]";
  return out.str();
}

void check_inside(const Eigen::Vector3f& lo, const Eigen::Vector3f& hi, const Eigen::Vector3f& box,
                  const std::string& field) {
  const Eigen::Vector3f half = 0.5f * box;
  for (int k = 0; k < 3; ++k) {
    // A small tolerance: scenes are written with round numbers at the walls.
    const float tol = 1e-4f * box[k];
    if (lo[k] < -half[k] - tol || hi[k] > half[k] + tol)
      throw SceneError(field + ": " + str(lo) + " .. " + str(hi) + " reaches outside the box " +
                       str(-half) + " .. " + str(half));
  }
}

std::string number(double v) {
  std::ostringstream out;
  out << v;
  return out.str();
}

// A size that must be a finite number > 0.
float positive(double v, const std::string& field, const char* unit) {
  if (!std::isfinite(v) || !(v > 0))
    throw SceneError(field + ": must be a finite number > 0" + unit + ", got " + number(v));
  return static_cast<float>(v);
}

}  // namespace

BodyDesc body_from_message(const v1::Body& b, const std::string& field, const std::string& base_dir,
                           bool confined) {
  BodyDesc body;
  const std::string& shape = b.shape();
  if (shape.empty()) throw SceneError(field + ".shape: missing (box, sphere, capsule or mesh)");
  if (shape == "box")
    body.shape = BodyShape::box;
  else if (shape == "sphere")
    body.shape = BodyShape::sphere;
  else if (shape == "capsule")
    body.shape = BodyShape::capsule;
  else if (shape == "mesh")
    body.shape = BodyShape::mesh;
  else
    throw SceneError(field + ".shape: unknown shape '" + shape +
                     "' (known: box, sphere, capsule, mesh)");
  if (b.kind().empty() || b.kind() == "static")
    body.kind = BodyKind::fixed;
  else if (b.kind() == "kinematic")
    body.kind = BodyKind::kinematic;
  else if (b.kind() == "dynamic")
    body.kind = BodyKind::dynamic;
  else
    throw SceneError(field + ".kind: unknown kind '" + b.kind() +
                     "' (known: static, kinematic, dynamic)");
  body.position = vec3(b.position(), field + ".position", Eigen::Vector3f::Zero());
  const Eigen::Vector3f axis = vec3(b.axis(), field + ".axis", Eigen::Vector3f(0, 0, 1));
  if (axis.norm() < 1e-6f) throw SceneError(field + ".axis: must not be the zero vector");
  if (!std::isfinite(b.angle_degrees()))
    throw SceneError(field + ".angle_degrees: must be a finite number, got " +
                     number(b.angle_degrees()));
  body.orientation = Eigen::Quaternionf(
      Eigen::AngleAxisf(float(b.angle_degrees() * std::numbers::pi / 180.0), axis.normalized()));
  body.scale = b.has_scale() ? positive(b.scale(), field + ".scale", "") : 1.0f;
  if (b.has_density()) body.density = positive(b.density(), field + ".density", " kg/m^3");
  body.velocity = vec3(b.velocity(), field + ".velocity", Eigen::Vector3f::Zero());
  body.angular_velocity =
      vec3(b.angular_velocity(), field + ".angular_velocity", Eigen::Vector3f::Zero());
  if (body.kind == BodyKind::fixed && !(b.velocity().empty() && b.angular_velocity().empty()))
    throw SceneError(field + ": a static body has no velocity or angular_velocity");

  // Each shape's own sizes, and none of another shape's.
  const bool box = body.shape == BodyShape::box, sphere = body.shape == BodyShape::sphere,
             capsule = body.shape == BodyShape::capsule, mesh = body.shape == BodyShape::mesh;
  const auto not_for = [&](bool present, bool allowed, const char* name) {
    if (present && !allowed)
      throw SceneError(field + "." + name + ": a " + shape + " has no " + name);
  };
  not_for(!b.half_extents().empty(), box, "half_extents");
  not_for(b.has_radius(), sphere || capsule, "radius");
  not_for(b.has_half_length(), capsule, "half_length");
  not_for(!b.mesh().empty(), mesh, "mesh");
  if (box) {
    if (b.half_extents().empty()) throw SceneError(field + ".half_extents: missing");
    body.half_extents = vec3(b.half_extents(), field + ".half_extents", Eigen::Vector3f::Zero());
    for (int a = 0; a < 3; ++a)
      if (!(body.half_extents[a] > 0))
        throw SceneError(field + ".half_extents: every half extent must be > 0 m, got " +
                         str(body.half_extents));
  }
  if (sphere || capsule) {
    if (!b.has_radius()) throw SceneError(field + ".radius: missing");
    body.radius = positive(b.radius(), field + ".radius", " m");
  }
  if (capsule) {
    if (!b.has_half_length()) throw SceneError(field + ".half_length: missing");
    body.half_length = positive(b.half_length(), field + ".half_length", " m");
  }
  if (mesh) {
    if (b.mesh().empty()) throw SceneError(field + ".mesh: missing (an .obj or .stl file)");
    std::filesystem::path path(b.mesh());
    if (confined) {
      const std::filesystem::path inside = path.lexically_normal();
      const bool escapes =
          path.has_root_path() || (!inside.empty() && *inside.begin() == "..") || inside == ".";
      if (escapes)
        throw SceneError(field + ".mesh: '" + b.mesh() +
                         "': a scene sent to the server may name only a file inside its scene "
                         "folder (" +
                         (base_dir.empty() ? std::string(".") : base_dir) +
                         "), by a relative path without '..'");
    }
    if (path.is_relative() && !base_dir.empty()) path = std::filesystem::path(base_dir) / path;
    body.mesh_path = path.lexically_normal().string();
    try {
      body.mesh = std::make_shared<const TriangleMesh>(read_mesh_file(body.mesh_path));
    } catch (const MeshError& e) {
      throw SceneError(field + ".mesh: " + e.what());
    }
  }
  return body;
}

SceneDesc scene_from_message(const v1::Scene& m, server::ServerParameters* server_values,
                             const std::string& base_dir, bool confined) {
  SceneDesc scene;  // starts with the built-in defaults for the box and the parameters
  scene.blocks.clear();
  scene.spheres.clear();
  scene.name = m.name().empty() ? "unnamed" : m.name();
  scene.description = m.description();

  scene.box_size = vec3(m.box().size(), "box.size", Eigen::Vector3f(1, 1, 1));
  for (int k = 0; k < 3; ++k)
    if (!(scene.box_size[k] > 0))
      throw SceneError("box.size: every edge must be > 0 m, got " + str(scene.box_size));
  scene.rotation_axis =
      vec3(m.box().rotation_axis(), "box.rotation_axis", Eigen::Vector3f(0, 0, 1));
  if (scene.rotation_axis.norm() < 1e-6f)
    throw SceneError("box.rotation_axis: must not be the zero vector");
  scene.rotation_axis.normalize();

  for (int i = 0; i < m.blocks_size(); ++i) {
    const auto& b = m.blocks(i);
    const std::string field = "blocks[" + std::to_string(i) + "]";
    FluidBlock block;
    block.min = vec3(b.min(), field + ".min", Eigen::Vector3f::Constant(NAN));
    block.max = vec3(b.max(), field + ".max", Eigen::Vector3f::Constant(NAN));
    if (b.min().empty() || b.max().empty()) throw SceneError(field + ": needs both min and max");
    for (int k = 0; k < 3; ++k)
      if (!(block.max[k] > block.min[k]))
        throw SceneError(field + ": max " + str(block.max) + " must exceed min " + str(block.min) +
                         " on every axis");
    block.velocity = vec3(b.velocity(), field + ".velocity", Eigen::Vector3f::Zero());
    check_inside(block.min, block.max, scene.box_size, field);
    scene.blocks.push_back(block);
  }
  for (int i = 0; i < m.spheres_size(); ++i) {
    const auto& s = m.spheres(i);
    const std::string field = "spheres[" + std::to_string(i) + "]";
    FluidSphere sphere;
    if (s.centre().empty()) throw SceneError(field + ".centre: missing");
    sphere.centre = vec3(s.centre(), field + ".centre", Eigen::Vector3f::Zero());
    if (!(s.radius() > 0) || !std::isfinite(s.radius()))
      throw SceneError(field + ".radius: must be a finite number > 0 m, got " +
                       std::to_string(s.radius()));
    sphere.radius = static_cast<float>(s.radius());
    sphere.velocity = vec3(s.velocity(), field + ".velocity", Eigen::Vector3f::Zero());
    const Eigen::Vector3f r = Eigen::Vector3f::Constant(sphere.radius);
    check_inside(sphere.centre - r, sphere.centre + r, scene.box_size, field);
    scene.spheres.push_back(sphere);
  }
  if (scene.blocks.empty() && scene.spheres.empty())
    throw SceneError("scene '" + scene.name + "': no fluid (give at least one of blocks, spheres)");
  for (int i = 0; i < m.bodies_size(); ++i)
    scene.bodies.push_back(
        body_from_message(m.bodies(i), "bodies[" + std::to_string(i) + "]", base_dir, confined));

  // Names of either table (server/server_parameters.h); the error says which table a bad value
  // belongs to, or lists both when the name is unknown.
  for (const auto& [name, value] : m.parameters()) {
    if (auto error = server::check_any_parameter(name, value)) {
      if (error->starts_with("unknown parameter"))
        throw SceneError("parameters." + name +
                         ": unknown parameter (known: " + server::all_parameter_names() + ")");
      throw SceneError("parameters." + *error);
    }
    if (const ParameterInfo* info = find_parameter(name))
      scene.params.*(info->field) = value;
    else if (server_values)
      server_values->*(server::find_server_parameter(name)->field) = value;
  }

  const std::string problem = validate_scene(scene);
  if (!problem.empty()) throw SceneError("scene '" + scene.name + "': " + problem);
  return scene;
}

SceneDesc scene_from_json(std::string_view json, server::ServerParameters* server_values,
                          const std::string& base_dir, bool confined) {
  // Two passes: the JSON is read into a generic Struct first so that parameter values can be
  // checked by name (protobuf's own message for a map value names only its index) and so that
  // switches may be written as true/false; the normalised text is then read into the schema.
  google::protobuf::Struct root;
  const google::protobuf::StringPiece text(json.data(), json.size());
  if (auto status = google::protobuf::util::JsonStringToMessage(text, &root); !status.ok())
    throw SceneError("scene JSON does not parse: " + std::string(status.message()));
  if (auto it = root.mutable_fields()->find("parameters"); it != root.mutable_fields()->end()) {
    if (!it->second.has_struct_value())
      throw SceneError("parameters: expected an object of name: number pairs");
    for (auto& [name, value] : *it->second.mutable_struct_value()->mutable_fields()) {
      if (value.kind_case() == google::protobuf::Value::kBoolValue) {
        value.set_number_value(value.bool_value() ? 1.0 : 0.0);
      } else if (const ParameterInfo* info = find_parameter(name);
                 info && info->kind == ParamKind::choice &&
                 value.kind_case() == google::protobuf::Value::kStringValue) {
        // A choice by name ("solver": "dfsph").
        double number = 0;
        if (auto error = parse_parameter(name, value.string_value(), number))
          throw SceneError("parameters." + *error);
        value.set_number_value(number);
      } else if (value.kind_case() != google::protobuf::Value::kNumberValue) {
        throw SceneError("parameters." + name + ": expected a number" +
                         (value.kind_case() == google::protobuf::Value::kStringValue
                              ? ", got the string \"" + value.string_value() + "\""
                              : std::string(", got another JSON type")));
      }
    }
  }
  std::string normalised;
  (void)google::protobuf::util::MessageToJsonString(root, &normalised);

  v1::Scene message;
  google::protobuf::util::JsonParseOptions options;
  options.ignore_unknown_fields = false;
  if (auto status = google::protobuf::util::JsonStringToMessage(normalised, &message, options);
      !status.ok())
    throw SceneError("scene JSON does not fit the scene schema: " + std::string(status.message()));
  return scene_from_message(message, server_values, base_dir, confined);
}

SceneDesc load_scene_file(const std::string& path, server::ServerParameters* server_values) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw SceneError("cannot open scene file '" + path + "'");
  std::ostringstream text;
  text << in.rdbuf();
  try {
    return scene_from_json(text.str(), server_values,
                           std::filesystem::path(path).parent_path().string());
  } catch (const SceneError& e) {
    throw SceneError(path + ": " + e.what());
  }
}

void scene_to_message(const SceneDesc& scene, v1::Scene& out) {
  out.Clear();
  out.set_name(scene.name);
  out.set_description(scene.description);
  auto put = [](google::protobuf::RepeatedField<double>* field, const Eigen::Vector3f& v) {
    for (int k = 0; k < 3; ++k) field->Add(v[k]);
  };
  put(out.mutable_box()->mutable_size(), scene.box_size);
  put(out.mutable_box()->mutable_rotation_axis(), scene.rotation_axis);
  for (const auto& b : scene.blocks) {
    auto* m = out.add_blocks();
    put(m->mutable_min(), b.min);
    put(m->mutable_max(), b.max);
    if (!b.velocity.isZero()) put(m->mutable_velocity(), b.velocity);
  }
  for (const auto& s : scene.spheres) {
    auto* m = out.add_spheres();
    put(m->mutable_centre(), s.centre);
    m->set_radius(s.radius);
    if (!s.velocity.isZero()) put(m->mutable_velocity(), s.velocity);
  }
  for (const auto& body : scene.bodies) {
    auto* m = out.add_bodies();
    m->set_shape(std::string(to_string(body.shape)));
    m->set_kind(std::string(to_string(body.kind)));
    put(m->mutable_position(), body.position);
    const Eigen::AngleAxisf turn(body.orientation.normalized());
    put(m->mutable_axis(), turn.axis());
    m->set_angle_degrees(double(turn.angle()) * 180.0 / std::numbers::pi);
    m->set_scale(body.scale);
    switch (body.shape) {
      case BodyShape::box:
        put(m->mutable_half_extents(), body.half_extents);
        break;
      case BodyShape::capsule:
        m->set_half_length(body.half_length);
        [[fallthrough]];
      case BodyShape::sphere:
        m->set_radius(body.radius);
        break;
      case BodyShape::mesh:
        m->set_mesh(std::filesystem::absolute(body.mesh_path).string());
        break;
    }
    if (body.density) m->set_density(*body.density);
    if (!body.velocity.isZero()) put(m->mutable_velocity(), body.velocity);
    if (!body.angular_velocity.isZero()) put(m->mutable_angular_velocity(), body.angular_velocity);
  }
  for (const auto& info : parameter_table())
    (*out.mutable_parameters())[std::string(info.name)] = scene.params.*(info.field);
}

std::string scene_to_json(const SceneDesc& scene) {
  v1::Scene message;
  scene_to_message(scene, message);
  std::string json;
  google::protobuf::util::JsonPrintOptions options;
  options.add_whitespace = true;
  options.preserve_proto_field_names = true;
  (void)google::protobuf::util::MessageToJsonString(message, &json, options);
  return json;
}

}  // namespace sph
