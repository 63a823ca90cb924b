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

// The deepest water along gravity (the y axis), m: the particles' volume over the area of each
// vertical column 3 x 3 bins of bin_x by bin_z (the fluid lattice's cells) in x and z, the
// largest over the columns. Gaps in a column (spray above a pool) do not count, and a thin sheet
// up a wall counts as thin. Non-finite positions are left out; water spread so thin over so wide
// a box that the bins would outnumber the particles 16 to 1 reads as its height plus two bins.
double deepest_water(const Particles& particles, float bin_x, float bin_z, float particle_volume);

// v += a dt, then x += v dt. Returns false when any velocity is non-finite or a particle moved
// more than max_move (m) in this step: the solver then rolls the sub-step back.
bool integrate(Particles& particles, float dt, float max_move);

}  // namespace sph
