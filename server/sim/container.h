// The container: a box centred at the origin that turns about an axis through its centre. Walls
// are handled in the box's frame, with the velocity taken relative to the moving wall.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "sph/particles.h"

namespace sph {

struct Container {
  Eigen::Vector3f half_size{0.5f, 0.5f, 0.5f};                      // m
  Eigen::Quaternionf orientation = Eigen::Quaternionf::Identity();  // world from box frame
  Eigen::Vector3f angular_velocity{0, 0, 0};                        // rad/s, world frame
  float restitution = 0.3f;  // fraction of the normal velocity (relative to the wall) kept
  float margin = 1e-6f;      // m: particles are put this far inside a wall, never on it

  bool rotated() const { return orientation.vec().squaredNorm() > 0; }
  bool moving() const { return angular_velocity.squaredNorm() > 0; }
};

// Every particle beyond a wall is put back on the inside (margin from the wall) and its normal
// velocity relative to the wall, v - omega x r, is reflected and scaled by the restitution. An
// unrotated, still box takes a path with no frame changes and no wall velocity at all.
// Returns the largest distance a particle had to be moved back (0 when all were inside), m.
float enforce_container(const Container& box, Particles& particles);

// Particles beyond a wall (must stay 0 after every step).
int count_outside(const Container& box, const Particles& particles);

}  // namespace sph
