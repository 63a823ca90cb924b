// Where the original program's fixed time step breaks down: for each stiffness k, the largest fixed dt (within
// the parameter table's time_step range) for which a short dam break stays stable, found by
// doubling/halving from the CFL prediction 0.25 h / sqrt(k) and then bisecting geometrically.
#pragma once

#include <functional>
#include <iosfwd>

#include "stability.h"

namespace sph::report {

struct DtLimitRow {
  double stiffness = 0;          // k, m^2/s^2
  double support = 0;            // h, m
  double cfl_dt = 0;             // 0.25 h / sqrt(k), s
  double largest_stable = 0;     // s; 0 when even the table's smallest step failed
  double smallest_unstable = 0;  // s; 0 when even the table's largest step was stable
  int probes = 0;
};

using ProbeRunner = std::function<StabilityResult(const FixedStepProbe&)>;

DtLimitRow find_largest_stable_dt(double stiffness, int particles, int steps,
                                  const ProbeRunner& run, std::ostream& progress,
                                  int bisections = 4);

}  // namespace sph::report
