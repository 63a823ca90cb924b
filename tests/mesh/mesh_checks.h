// Particle set-ups and mesh checks shared by the surface mesh tests.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "sph/surface_mesh.h"
#include "sph/surface_mesh_check.h"

namespace sph::test {

// Packed x y z positions on a cubic lattice of spacing d: the lattice sites (min + (i + 1/2) d)
// inside the ball of radius r about centre.
std::vector<float> lattice_ball(const Eigen::Vector3f& centre, float r, float d);
// The lattice sites min + (i + 1/2) d inside the box [min, max]: the particles of a block of
// fluid that fills it exactly.
std::vector<float> lattice_block(const Eigen::Vector3f& min, const Eigen::Vector3f& max, float d);
// Applies p -> rotation * p to packed positions.
std::vector<float> rotated(const std::vector<float>& positions, const Eigen::Quaternionf& rotation);

}  // namespace sph::test
