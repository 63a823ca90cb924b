#include "sph/scene.h"

#include <cmath>
#include <sstream>

#include "bodies.h"

namespace sph {

SceneDesc default_scene() {
  // A dam break: a 0.4 x 0.8 x 1 m column against the -x wall of the 1 m cube, released at t = 0.
  SceneDesc scene;
  scene.name = "dam_break";
  scene.description = "A block of water released at one side of the 1 m cube.";
  scene.box_size = {1, 1, 1};
  scene.rotation_axis = {0, 0, 1};
  scene.blocks.push_back(FluidBlock{{-0.5f, -0.5f, -0.5f}, {-0.1f, 0.3f, 0.5f}, {0, 0, 0}});
  // Water's surface tension acts on scales far below this resolution (h ~ 5 cm); leaving it out
  // saves the colour-field pass. Scenes that want it (the droplet) turn it on.
  scene.params.surface_tension = 0;
  return scene;
}

SceneDesc builtin_scene() {
  SceneDesc scene = default_scene();
  scene.params.solver = double(Solver::dfsph);
  // Water at a wall is no-slip. The parameter's default stays free slip for Müller's solver, whose
  // lattice start under no-slip walls keeps a shear a liquid cannot (README, "Walls with
  // friction"). Under DFSPH a fixed submerged box feels 1.016-1.030 of Archimedes under no slip
  // (1.015-1.017 free slip), every quick still-water and dam-break gate holds, and this scene
  // settles sooner in fewer sub-steps (README, "Walls with friction").
  scene.params.wall_slip = 0;
  return scene;
}

namespace {

bool finite(const Eigen::Vector3f& v) {
  return v.allFinite();
}

// Inside the box with a tolerance of a millionth of its size (scene files carry decimals).
bool inside(const Eigen::Vector3f& p, const Eigen::Vector3f& half) {
  const float tol = 1e-6f * half.maxCoeff();
  return (p.array().abs() <= half.array() + tol).all();
}

std::string vec(const Eigen::Vector3f& v) {
  std::ostringstream s;
  s << "[" << v.x() << ", " << v.y() << ", " << v.z() << "]";
  return s.str();
}

std::string positive(float v) {
  return std::isfinite(v) && v > 0 ? "" : "must be a finite number > 0, got " + std::to_string(v);
}

}  // namespace

std::string validate_body(const BodyDesc& body, const std::string& field,
                          const Eigen::Vector3f& half) {
  std::ostringstream err;
  if (body.kind != BodyKind::fixed && body.kind != BodyKind::kinematic &&
      body.kind != BodyKind::dynamic)
    return field + ".kind: not a kind of body";
  if (body.kind == BodyKind::dynamic && !body.density)
    return field + ".density: a dynamic body needs a density (kg/m^3)";
  if (!finite(body.position)) return field + ".position: must be finite numbers";
  if (!body.orientation.coeffs().allFinite() || body.orientation.norm() < 1e-6f)
    return field + ": the orientation must be a finite rotation";
  if (!finite(body.velocity) || !finite(body.angular_velocity))
    return field + ": velocity and angular_velocity must be finite numbers";
  if (auto e = positive(body.scale); !e.empty()) return field + ".scale: " + e;
  if (body.density)
    if (auto e = positive(*body.density); !e.empty()) return field + ".density (kg/m^3): " + e;
  switch (body.shape) {
    case BodyShape::box:
      for (int a = 0; a < 3; ++a)
        if (auto e = positive(body.half_extents[a]); !e.empty())
          return field + ".half_extents: every half extent " + e + " (m)";
      break;
    case BodyShape::sphere:
      if (auto e = positive(body.radius); !e.empty()) return field + ".radius: " + e + " (m)";
      break;
    case BodyShape::capsule:
      if (auto e = positive(body.radius); !e.empty()) return field + ".radius: " + e + " (m)";
      if (auto e = positive(body.half_length); !e.empty())
        return field + ".half_length: " + e + " (m; a capsule of length 0 is a sphere)";
      break;
    case BodyShape::mesh:
      if (!body.mesh || body.mesh->triangles.empty())
        return field + ".mesh: the mesh has no triangles";
      for (const auto& t : body.mesh->triangles)
        for (const auto v : t)
          if (v >= body.mesh->vertices.size())
            return field + ".mesh: a triangle names a vertex that does not exist";
      break;
  }
  for (const Eigen::Vector3f& p : body_extreme_points(body))
    if (!inside(p, half)) {
      err << field << ": the " << to_string(body.shape) << " at " << vec(body.position)
          << " reaches outside the box (to " << vec(p) << "; corners at +-" << vec(half) << ")";
      return err.str();
    }
  return "";
}

std::string_view to_string(BodyShape shape) {
  switch (shape) {
    case BodyShape::box:
      return "box";
    case BodyShape::sphere:
      return "sphere";
    case BodyShape::capsule:
      return "capsule";
    case BodyShape::mesh:
      return "mesh";
  }
  return "unknown";
}

std::string_view to_string(BodyKind kind) {
  switch (kind) {
    case BodyKind::fixed:
      return "static";
    case BodyKind::kinematic:
      return "kinematic";
    case BodyKind::dynamic:
      return "dynamic";
  }
  return "unknown";
}

std::string validate_scene(const SceneDesc& scene) {
  std::ostringstream err;
  if (!finite(scene.box_size) || (scene.box_size.array() <= 0).any()) {
    err << "box.size " << vec(scene.box_size) << ": every edge must be a positive length (m)";
    return err.str();
  }
  if (!finite(scene.rotation_axis) || scene.rotation_axis.norm() < 1e-6f) {
    err << "box.rotation_axis " << vec(scene.rotation_axis) << ": must be a non-zero direction";
    return err.str();
  }
  if (scene.blocks.empty() && scene.spheres.empty())
    return "the scene has no fluid: give at least one entry in blocks or spheres";
  const Eigen::Vector3f half = 0.5f * scene.box_size;
  for (std::size_t i = 0; i < scene.blocks.size(); ++i) {
    const FluidBlock& b = scene.blocks[i];
    if (!finite(b.min) || !finite(b.max) || !finite(b.velocity)) {
      err << "blocks[" << i << "]: min, max and velocity must be finite numbers";
      return err.str();
    }
    if ((b.max.array() <= b.min.array()).any()) {
      err << "blocks[" << i << "]: max " << vec(b.max) << " must exceed min " << vec(b.min)
          << " on every axis (empty volume)";
      return err.str();
    }
    if (!inside(b.min, half) || !inside(b.max, half)) {
      err << "blocks[" << i << "]: " << vec(b.min) << " .. " << vec(b.max)
          << " reaches outside the box (corners at +-" << vec(half) << ")";
      return err.str();
    }
  }
  for (std::size_t i = 0; i < scene.spheres.size(); ++i) {
    const FluidSphere& s = scene.spheres[i];
    if (!finite(s.centre) || !std::isfinite(s.radius) || !finite(s.velocity)) {
      err << "spheres[" << i << "]: centre, radius and velocity must be finite numbers";
      return err.str();
    }
    if (s.radius <= 0) {
      err << "spheres[" << i << "]: radius " << s.radius << " must be positive (m)";
      return err.str();
    }
    const Eigen::Vector3f r = Eigen::Vector3f::Constant(s.radius);
    if (!inside(s.centre - r, half) || !inside(s.centre + r, half)) {
      err << "spheres[" << i << "]: centre " << vec(s.centre) << " radius " << s.radius
          << " reaches outside the box (corners at +-" << vec(half) << ")";
      return err.str();
    }
  }
  for (std::size_t i = 0; i < scene.bodies.size(); ++i)
    if (std::string e = validate_body(scene.bodies[i], "bodies[" + std::to_string(i) + "]", half);
        !e.empty())
      return e;
  return "";
}

}  // namespace sph
