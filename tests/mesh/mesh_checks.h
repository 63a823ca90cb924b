// Particle set-ups and mesh checks shared by the surface mesh tests.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "surface_mesh.h"

namespace sph::test {

// Packed x y z positions on a cubic lattice of spacing d: the lattice sites (min + (i + 1/2) d)
// inside the ball of radius r about centre.
std::vector<float> lattice_ball(const Eigen::Vector3f& centre, float r, float d);
// The lattice sites min + (i + 1/2) d inside the box [min, max]: the particles of a block of
// fluid that fills it exactly.
std::vector<float> lattice_block(const Eigen::Vector3f& min, const Eigen::Vector3f& max, float d);
// Applies p -> rotation * p to packed positions.
std::vector<float> rotated(const std::vector<float>& positions, const Eigen::Quaternionf& rotation);

// "" when the mesh is a closed, consistently oriented 2-manifold: indices in range, no
// triangle with a repeated vertex or an area below min_area, every directed edge used once and its
// reverse once (so each edge is shared by exactly two triangles), the triangles around each vertex
// a single fan, finite vertices and unit normals. Otherwise what is wrong, for the failure message.
std::string topology_problem(const SurfaceMesh& mesh, double min_area);

// The volume enclosed by a closed mesh, by the divergence theorem: V = 1/6 sum a . (b x c).
double enclosed_volume(const SurfaceMesh& mesh);

Eigen::Vector3f vertex(const SurfaceMesh& mesh, std::size_t i);
Eigen::Vector3f normal(const SurfaceMesh& mesh, std::size_t i);

}  // namespace sph::test
