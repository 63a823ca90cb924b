// Initial particles: the scene's fluid volumes filled on one cubic lattice of spacing d, and the
// particle mass calibrated against that lattice.
#pragma once

#include <Eigen/Core>
#include <cstddef>
#include <vector>

#include "kernels.h"
#include "sph/scene.h"

namespace sph {

struct FluidLattice {
  float spacing = 0;              // d = cbrt(dx dy dz), m
  Eigen::Vector3f cell{0, 0, 0};  // the lattice's spacing per axis, m
  std::vector<Eigen::Vector3f> position;
  std::vector<Eigen::Vector3f> velocity;
};

// Sum of the blocks' and spheres' volumes, m^3 (overlaps counted twice; only used for d).
double fluid_volume(const SceneDesc& scene);

// Fills the volumes on one lattice for the whole box, with a whole number of cells of about d
// along each edge, so overlapping volumes share points and the outermost points sit half a cell
// from the walls. d starts
// at cbrt(volume / requested) and is refined a few times so the count lands near `requested`; the
// actual count is whatever the lattice holds (at least one particle).
FluidLattice fill_fluid(const SceneDesc& scene, std::size_t requested);

// m = rho0 / sum_j W(|x_j|) (the solver's density kernel: DensityKernel for Müller's solver,
// CubicSplineKernel for DFSPH) over an infinite lattice of these spacings, the particle itself
// included, so that the density summation gives exactly rho0 inside a fluid at rest.
// At h = 2d on a cubic lattice m is 1.000 rho0 d^3 for CubicSplineKernel, 0.990 for plain poly6,
// and 0.939 for DensityKernel, whose straight core raises the particle's own term.
template <class Kernel>
float calibrated_mass(float rest_density, const Eigen::Vector3f& cell, const Kernel& kernel) {
  const Eigen::Vector3i reach =
      (Eigen::Vector3f::Constant(kernel.h).cwiseQuotient(cell)).array().ceil().template cast<int>();
  double sum = 0;
  for (int k = -reach.z(); k <= reach.z(); ++k)
    for (int j = -reach.y(); j <= reach.y(); ++j)
      for (int i = -reach.x(); i <= reach.x(); ++i)
        sum += kernel.value(
            cell.cwiseProduct(Eigen::Vector3f(float(i), float(j), float(k))).squaredNorm());
  return float(rest_density / sum);
}

}  // namespace sph
