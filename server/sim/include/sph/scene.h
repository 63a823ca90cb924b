// The library's own plain scene description. Scene files and the wire use the protobuf `Scene`
// message; common/scene_loader translates it into this, so the library stays free of protobuf.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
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

// A closed triangle mesh (sph/mesh_io.h reads and checks it), in the body's own frame, unscaled.
struct TriangleMesh {
  std::vector<Eigen::Vector3f> vertices;
  std::vector<std::array<std::uint32_t, 3>> triangles;  // counter-clockwise seen from outside
};

enum class BodyShape { box, sphere, capsule, mesh };
// static: fixed in the box (it turns with the box). kinematic and dynamic are parsed and refused
// for now (validate_scene).
enum class BodyKind { fixed, kinematic, dynamic };

// A solid body in the water (bodies.h: its boundary particles). Pose in the box frame at angle 0:
// body point x_b maps to position + orientation * (scale * x_b), and the box's rotation then
// carries it along. Shapes in their own frame, centred at the origin:
//   box: |x_a| <= half_extents[a];  sphere: |x| <= radius;
//   capsule: the points within radius of the segment from -half_length to +half_length on y;
//   mesh: the inside of the closed mesh (its vertices as read, times scale).
struct BodyDesc {
  BodyShape shape = BodyShape::box;
  BodyKind kind = BodyKind::fixed;
  Eigen::Vector3f position{0, 0, 0};  // m
  Eigen::Quaternionf orientation = Eigen::Quaternionf::Identity();
  float scale = 1;
  Eigen::Vector3f half_extents{0, 0, 0};  // box, m (before scale)
  float radius = 0;                       // sphere, capsule, m (before scale)
  float half_length = 0;                  // capsule, m (before scale)
  std::string mesh_path;                  // mesh: the file it was read from (resolved)
  std::shared_ptr<const TriangleMesh> mesh;
  std::optional<float> density;  // kg/m^3; for dynamic bodies (checked wherever given)
  // Kinematic: the motion (bodies.h); dynamic: the initial motion. Box frame, m/s and rad/s.
  Eigen::Vector3f velocity{0, 0, 0}, angular_velocity{0, 0, 0};
};

std::string_view to_string(BodyShape shape);
std::string_view to_string(BodyKind kind);

struct SceneDesc {
  std::string name = "dam_break";
  std::string description;
  Eigen::Vector3f box_size{1, 1, 1};       // edge lengths, m; the box is centred at the origin
  Eigen::Vector3f rotation_axis{0, 0, 1};  // towards the default camera (+z)
  std::vector<FluidBlock> blocks;
  std::vector<FluidSphere> spheres;
  std::vector<BodyDesc> bodies;
  Parameters params;
};

// The reference dam break in the unit cube, with the parameter table's defaults (Müller's
// solver): the base of the tests', the stability suite's and the benchmarks' set-ups, and what a
// scene file's missing fields default to.
SceneDesc default_scene();

// The scene a user gets without a scene file (sph-server, sph-run, sph-bench --realtime): the
// reference dam break under DFSPH, its walls no-slip. It steps 1.6 times as fast as under Müller's
// solver and stays within 2.5% of the rest density where Müller's compresses by up to 10% (README,
// "The built-in scene"). tests/server: ServerCommands.TheBuiltInSceneIsTheDamBreakUnderDfsph.
SceneDesc builtin_scene();

// Checks that do not need the parameter table's ranges (those are checked where values are set):
// box size positive, fluid inside the box, no empty volume; bodies: sizes finite and positive,
// inside the box, a closed non-empty mesh, density finite and positive where given, kind static.
// Returns an error message naming the field (e.g. "bodies[1].radius ...") or "".
std::string validate_scene(const SceneDesc& scene);

}  // namespace sph
