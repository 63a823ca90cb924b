// Steps a simulation and checks every step independently of the library's own statistics: any
// non-finite value in the particle arrays, any particle outside the container (in the box frame),
// the largest compression, the sub-step sizes and the guard events.
#pragma once

#include <chrono>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "sph/simulation.h"

namespace sph::report {

struct Health {
  bool non_finite = false;       // a NaN or inf was seen in position, velocity, density or pressure
  int max_outside = 0;           // most particles outside the box after one step (own check)
  int max_outside_reported = 0;  // the same from StepStats::particles_outside
  double max_density_error = 0;  // largest (rho - rho0)/rho0 over particles and steps
  double late_density_error = 0;  // the same over the second half of the steps
  double min_dt = std::numeric_limits<double>::infinity();  // smallest sub-step, s
  double max_dt = 0;                                        // largest sub-step, s
  long steps = 0;                                           // user steps
  long substeps = 0;
  std::uint64_t guard_events = 0;  // rolled-back sub-steps since restart
  double sim_time = 0;             // s
  double wall_s = 0;               // seconds spent inside Simulation::step()
  double cpu_s = 0;                // process CPU seconds (all threads) inside step(): less
                                   // sensitive than wall time to other jobs on the machine
  double max_speed = 0;            // m/s, largest seen
  // The farthest the boundary stage put a particle back inside the box, m
  // (StepStats::wall_penetration_max): how far the walls let the fluid through. The count of
  // particles outside cannot show that, as the boundary stage clamps every one back first.
  double max_wall_penetration = 0;
  double mean_dt() const { return substeps > 0 ? sim_time / substeps : 0.0; }
};

class RunMonitor {
 public:
  explicit RunMonitor(Simulation& sim);
  // One user step, timed, then checked. Returns the library's statistics of the step.
  const StepStats& step();
  // Checks the current state without stepping (e.g. the initial state).
  void check();
  // Marks the start of the "late" half used by Health::late_density_error.
  void start_late_phase() { late_ = true; }
  const Health& health() const { return health_; }
  // Largest compression over the steps from `first_step` (0-based) on; 0 when there are none.
  double max_compression_from(std::size_t first_step) const;
  Simulation& sim() { return sim_; }

 private:
  Simulation& sim_;
  Health health_;
  bool late_ = false;
  std::vector<double> step_compression_;  // largest (rho - rho0)/rho0 after each step
  double last_compression_ = 0;
};

// Particles outside the container, in the box frame; tolerance 1e-5 of the largest box edge so
// that rounding in the rotation does not count.
int count_outside(const Simulation& sim);

// CPU seconds used by this process so far, all threads.
double process_cpu_seconds();
// The 1-minute load average of the machine (/proc/loadavg), or -1 when unknown.
double load_average();
bool any_non_finite(const Particles& p);

}  // namespace sph::report
