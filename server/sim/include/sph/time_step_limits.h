// Stability limits of an explicit SPH step (docs/design.md, "Time step"): the step actually taken
// obeys all of them when adaptive_time_step is on; the user's time_step is only the largest step.
#pragma once

#include "sph/parameters.h"

namespace sph {

struct StabilityLimits {
  double sound = 0;            // 0.25 h / (c + |v|max), c = sqrt(k)  (CFL)
  double viscous = 0;          // 0.125 h^2 / nu, nu = mu / rho0
  double force = 0;            // 0.25 sqrt(h / |a|max)
  double surface_tension = 0;  // 0.25 sqrt(rho0 h^3 / (2 pi sigma))
  double smallest() const;
};

// A limit that does not apply (mu = 0, sigma = 0, a = 0) is +infinity.
StabilityLimits stability_limits(const Parameters& params, double h, double max_speed,
                                 double max_accel);

// The one fixed step policy: the step a fluid at rest may take, the sound limit 0.25 h / c with
// no flow speed. Runs with adaptive_time_step = 0 that want a well-chosen step use this.
double fixed_time_step(const Parameters& params, double h);

}  // namespace sph
