// Stability limits of an explicit SPH step (see DESIGN.md): the step actually taken obeys all
// of them when adaptive_time_step is on; the user's time_step is only the largest step.
#pragma once

#include "parameters.h"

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

}  // namespace sph
