// The library's own plain scene description. Scene files and the wire use the protobuf `Scene`
// message; common/scene_loader translates it into this, so the library stays free of protobuf.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "sph/parameters.h"

namespace sph {

struct FluidBlock {
  Eigen::Vector3f min{0, 0, 0};  // m, world frame, box centred at the origin
  Eigen::Vector3f max{0, 0, 0};
  Eigen::Vector3f velocity{0, 0, 0};  // initial velocity, m/s
};

struct FluidSphere {
  Eigen::Vector3f centre{0, 0, 0};
  float radius = 0;
  Eigen::Vector3f velocity{0, 0, 0};
};

struct SceneDesc {
  std::string name = "dam_break";
  std::string description;
  Eigen::Vector3f box_size{1, 1, 1};       // edge lengths, m; the box is centred at the origin
  Eigen::Vector3f rotation_axis{0, 0, 1};  // towards the default camera (+z)
  std::vector<FluidBlock> blocks;
  std::vector<FluidSphere> spheres;
  Parameters params;
};

// The built-in default scene: a dam break in the unit cube.
SceneDesc default_scene();

// Checks that do not need the parameter table's ranges (those are checked where values are set):
// box size positive, fluid inside the box, no empty volume. Returns an error message or "".
std::string validate_scene(const SceneDesc& scene);

}  // namespace sph
