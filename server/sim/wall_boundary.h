// The container walls as seen by the SPH sums. Without them a particle near a wall misses part of
// its kernel support: its density comes out 30-40% low, its pressure is clamped to zero, and the
// fluid beside a wall is squeezed into the wall plane and squirts along it (a column at rest then
// explodes). In the spirit of the wall weight functions of Harada, Koshizuka & Kawaguchi 2007
// ("Smoothed particle hydrodynamics on GPUs"), the space beyond the walls is filled with virtual
// particles continuing the initial lattice; their contributions depend only on the distances to
// the nearest wall on each axis and are tabulated once per restart (one, two or three walls near:
// a face, an edge, a corner, each table summing the union of the regions beyond, no double count):
//   density   rho_wall = m sum_v W_poly6(|x - x_v|)
//   pressure  a_wall   = -m p_i/rho_i^2 sum_v grad W_spiky(x - x_v): the symmetric pressure term
//             with the virtual particles mirroring p_i and rho_i; it points into the fluid.
// For a fluid at rest on the lattice both are exact: every particle has density rho0 and a
// uniform pressure exerts no net force on it.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "kernels.h"

namespace sph {

struct WallTerms {
  float density = 0;              // kg/m^3
  Eigen::Vector3f push{0, 0, 0};  // box frame; times p_i/rho_i^2 gives m/s^2
};

class WallBoundary {
 public:
  WallBoundary() = default;
  WallBoundary(float spacing, float mass, const Kernels& kernels);

  // p_box: position in the box frame; half: the box's half edges.
  WallTerms evaluate(const Eigen::Vector3f& p_box, const Eigen::Vector3f& half) const;
  float support() const { return h_; }

 private:
  struct Table {
    int samples = 0;          // intervals per axis over [0, h]
    int dims = 0;             // 1, 2 or 3 walls near
    std::vector<float> data;  // per node: density, then dims push components
  };
  void build(Table& t, int dims, int samples) const;
  float d_ = 0, h_ = 0, mass_ = 0;
  Kernels kernels_{1.0f};
  Table face_, edge_, corner_;
};

}  // namespace sph
