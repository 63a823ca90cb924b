#include "fixed_step_study.h"

#include <algorithm>
#include <cmath>
#include <ostream>

#include "sph/parameters.h"
#include "sph/time_step_limits.h"

namespace sph::report {

DtLimitRow find_largest_stable_dt(double stiffness, int particles, int steps,
                                  const ProbeRunner& run, std::ostream& progress, int bisections) {
  const ParameterInfo* info = find_parameter("time_step");
  const double dt_min = info->min, dt_max = info->max;
  DtLimitRow row;
  row.stiffness = stiffness;
  row.support = probe_support_radius(particles);
  Parameters probe;
  probe.stiffness = stiffness;
  row.cfl_dt = fixed_time_step(probe, row.support);

  auto stable = [&](double dt) {
    ++row.probes;
    const bool ok = probe_stable(run({stiffness, dt, particles, steps}));
    progress << "    k = " << stiffness << ", dt = " << dt << ": " << (ok ? "stable" : "breaks")
             << "\n"
             << std::flush;
    return ok;
  };

  double dt = std::clamp(row.cfl_dt, dt_min, dt_max);
  double lo = 0, hi = 0;  // largest stable, smallest unstable seen (0: none)
  if (stable(dt)) {
    lo = dt;
    while (lo < dt_max) {
      const double next = std::min(2 * lo, dt_max);
      if (stable(next)) {
        lo = next;
      } else {
        hi = next;
        break;
      }
    }
  } else {
    hi = dt;
    while (hi > dt_min) {
      const double next = std::max(0.5 * hi, dt_min);
      if (stable(next)) {
        lo = next;
        break;
      }
      hi = next;
    }
  }
  if (lo > 0 && hi > 0) {
    for (int i = 0; i < bisections; ++i) {
      const double mid = std::sqrt(lo * hi);
      if (stable(mid))
        lo = mid;
      else
        hi = mid;
    }
  }
  row.largest_stable = lo;
  row.smallest_unstable = hi;
  return row;
}

}  // namespace sph::report
