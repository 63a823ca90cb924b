// Surface reconstruction: marching cubes (Lorensen & Cline 1987) over a scalar field of the
// particles, sampled on a grid aligned with the container. Only cells near particles are touched,
// so the cost follows the fluid's surface, not the container's volume.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <memory>
#include <vector>

namespace sph {

struct SurfaceMesh {
  std::vector<float> vertices;         // 3 floats per vertex, world frame, m
  std::vector<float> normals;          // 3 floats per vertex, unit, pointing out of the fluid
  std::vector<std::uint32_t> indices;  // 3 per triangle, counter-clockwise seen from outside
  std::size_t vertex_count() const { return vertices.size() / 3; }
  std::size_t triangle_count() const { return indices.size() / 3; }
  void clear() {
    vertices.clear();
    normals.clear();
    indices.clear();
  }
};

struct SurfaceMeshSettings {
  float support_radius = 0;  // h, m
  float spacing = 0;         // initial particle spacing d, m (sets the field's scale)
  float grid_spacing = 0;    // marching-cubes cell edge, m (the mesh_spacing parameter times h)
  Eigen::Vector3f box_size{1, 1, 1};                                // container edges, m
  Eigen::Quaternionf orientation = Eigen::Quaternionf::Identity();  // world from box frame
  // The surface is where the field sum_j d^3 W_poly6(x - x_j) (the fluid's smoothed volume
  // fraction: ~1 inside, 0 outside) equals this. 1/2 puts a flat free surface where the fluid
  // ends, half a particle spacing above the top layer of particles (tests/mesh checks it).
  float iso_level = 0.5f;
  // Radius of the field's kernel in units of support_radius. 1 samples the fluid as the solver
  // sees it; the iso-surface of disordered particles then carries bumps of about a particle
  // spacing. 1.5 smooths them away at about 1.6 times the cost (sph-meshbench measures both).
  float kernel_scale = 1.0f;
};

// What the last build did and where its time went (wall clock, ms).
struct SurfaceMeshStats {
  double field_ms = 0;    // particles to the sparse field (mirroring, binning, splatting)
  double contour_ms = 0;  // marching cubes: counting, vertices and normals, triangles
  double total_ms = 0;
  std::size_t splats = 0;         // particles plus their mirror images across nearby walls
  std::size_t active_blocks = 0;  // blocks of 8^3 grid nodes that were sampled
  std::size_t grid_blocks = 0;    // blocks of the whole grid (what a dense grid would touch)
};

// Holds the scratch buffers between calls so that a steady stream of meshes allocates nothing.
class SurfaceMesher {
 public:
  SurfaceMesher();
  ~SurfaceMesher();
  // positions: n packed x y z float32 in the world frame. The mesh is closed where the fluid
  // touches a wall.
  void build(const float* positions, std::size_t n, const SurfaceMeshSettings& settings,
             SurfaceMesh& out);
  const SurfaceMeshStats& last_stats() const;

 private:
  struct Workspace;
  std::unique_ptr<Workspace> ws_;
};

}  // namespace sph
