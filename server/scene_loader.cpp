#include "scene_loader.h"

#include <google/protobuf/struct.pb.h>
#include <google/protobuf/util/json_util.h>

#include <cmath>
#include <fstream>
#include <sstream>

#include "scene.pb.h"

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

}  // namespace

SceneDesc scene_from_message(const v1::Scene& m, server::ServerParameters* server_values) {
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

  // Names of either table (server/server_parameters.h); the error says which table a bad value
  // belongs to, or lists both when the name is unknown.
  for (const auto& [name, value] : m.parameters()) {
    if (auto error = server::check_any_parameter(name, value)) {
      if (error->starts_with("unknown parameter"))
        throw SceneError("parameters." + name + ": unknown parameter (known: " +
                         server::all_parameter_names() + ")");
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

SceneDesc scene_from_json(std::string_view json, server::ServerParameters* server_values) {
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
  return scene_from_message(message, server_values);
}

SceneDesc load_scene_file(const std::string& path, server::ServerParameters* server_values) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw SceneError("cannot open scene file '" + path + "'");
  std::ostringstream text;
  text << in.rdbuf();
  try {
    return scene_from_json(text.str(), server_values);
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
