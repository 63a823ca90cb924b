// Checks of a surface mesh's topology and volume, for tests and benchmarks (not the hot path).
#pragma once

#include <Eigen/Core>
#include <string>

#include "sph/surface_mesh.h"

namespace sph {

// "" when the mesh is a closed, consistently oriented 2-manifold: indices in range, no
// triangle with a repeated vertex or an area below min_area (m^2), every directed edge used once
// and its reverse once (so each edge is shared by exactly two triangles), the triangles around
// each vertex a single fan, finite vertices and unit normals. Otherwise what is wrong.
std::string topology_problem(const SurfaceMesh& mesh, double min_area);

// The volume enclosed by a closed mesh (m^3), by the divergence theorem: V = 1/6 sum a . (b x c).
// Positive when the triangles wind counter-clockwise seen from outside.
double enclosed_volume(const SurfaceMesh& mesh);

Eigen::Vector3f mesh_vertex(const SurfaceMesh& mesh, std::size_t i);
Eigen::Vector3f mesh_normal(const SurfaceMesh& mesh, std::size_t i);

}  // namespace sph
