// Time integration: symplectic Euler (v then x), with the checks the solver's guard needs.
#pragma once

#include "sph/particles.h"

namespace sph {

struct MotionBounds {
  double max_speed = 0;  // m/s
  double max_accel = 0;  // m/s^2
};
// NaN is ignored by the max reductions; the integrate check catches it.
MotionBounds motion_bounds(const Particles& particles);

// v += a dt, then x += v dt. Returns false when any velocity is non-finite or a particle moved
// more than max_move (m) in this step: the solver then rolls the sub-step back.
bool integrate(Particles& particles, float dt, float max_move);

}  // namespace sph
