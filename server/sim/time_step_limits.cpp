#include "sph/time_step_limits.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

namespace sph {

double StabilityLimits::smallest() const {
  return std::min({sound, viscous, force, surface_tension});
}

StabilityLimits stability_limits(const Parameters& params, double h, double max_speed,
                                 double max_accel) {
  constexpr double inf = std::numeric_limits<double>::infinity();
  StabilityLimits l;
  const double c = std::sqrt(params.stiffness);  // dp/drho = k for p = k (rho - rho0)
  l.sound = 0.25 * h / (c + max_speed);
  const double nu = params.viscosity / params.rest_density;
  l.viscous = nu > 0 ? 0.125 * h * h / nu : inf;
  l.force = max_accel > 0 ? 0.25 * std::sqrt(h / max_accel) : inf;
  l.surface_tension = params.surface_tension > 0
                          ? 0.25 * std::sqrt(params.rest_density * h * h * h /
                                             (2 * std::numbers::pi * params.surface_tension))
                          : inf;
  return l;
}

double fixed_time_step(const Parameters& params, double h) {
  return stability_limits(params, h, 0.0, 0.0).sound;
}

}  // namespace sph
