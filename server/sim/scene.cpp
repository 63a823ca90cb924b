#include "sph/scene.h"

#include <cmath>
#include <sstream>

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

}  // namespace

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
  return "";
}

}  // namespace sph
