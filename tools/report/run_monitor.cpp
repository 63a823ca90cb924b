#include "run_monitor.h"

#include <time.h>

#include <algorithm>
#include <cmath>
#include <fstream>

namespace sph::report {

namespace {

bool finite(const Eigen::Vector3f& v) {
  return v.allFinite();
}

}  // namespace

bool any_non_finite(const Particles& p) {
  const std::size_t n = p.size();
  for (std::size_t i = 0; i < n; ++i) {
    if (!finite(p.position[i]) || !finite(p.velocity[i])) return true;
    if (i < p.density.size() && !std::isfinite(p.density[i])) return true;
    if (i < p.pressure.size() && !std::isfinite(p.pressure[i])) return true;
  }
  return false;
}

int count_outside(const Simulation& sim) {
  const Eigen::Vector3f half = 0.5f * sim.scene().box_size;
  const float tol = 1e-5f * sim.scene().box_size.maxCoeff();
  const Eigen::Quaternionf box_from_world = sim.orientation().conjugate();
  int outside = 0;
  for (const auto& x : sim.particles().position) {
    const Eigen::Vector3f b = box_from_world * x;
    if (!b.allFinite() || (b.cwiseAbs() - half).maxCoeff() > tol) ++outside;
  }
  return outside;
}

double process_cpu_seconds() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

double load_average() {
  std::ifstream in("/proc/loadavg");
  double one_minute = -1;
  if (!(in >> one_minute)) return -1;
  return one_minute;
}

RunMonitor::RunMonitor(Simulation& sim) : sim_(sim) {}

void RunMonitor::check() {
  const Particles& p = sim_.particles();
  if (any_non_finite(p)) health_.non_finite = true;
  health_.max_outside = std::max(health_.max_outside, count_outside(sim_));
  const double rho0 = sim_.parameters().rest_density;
  double worst = 0;
  for (float rho : p.density)
    if (std::isfinite(rho)) worst = std::max(worst, (rho - rho0) / rho0);
  health_.max_density_error = std::max(health_.max_density_error, worst);
  last_compression_ = worst;
  if (late_) health_.late_density_error = std::max(health_.late_density_error, worst);
}

const StepStats& RunMonitor::step() {
  const auto start = std::chrono::steady_clock::now();
  const double cpu_start = process_cpu_seconds();
  const StepStats& s = sim_.step();
  health_.wall_s += std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  health_.cpu_s += process_cpu_seconds() - cpu_start;
  ++health_.steps;
  health_.substeps += s.substeps;
  health_.sim_time = sim_.time();
  if (s.substeps > 0) {
    // The library reports the step's total dt; sub-steps of one step may differ, so the mean
    // sub-step of this step bounds the smallest and largest from inside.
    const double sub = s.dt / s.substeps;
    health_.min_dt = std::min(health_.min_dt, sub);
    health_.max_dt = std::max(health_.max_dt, sub);
  }
  health_.guard_events = s.guard_events;
  health_.max_outside_reported = std::max(health_.max_outside_reported, s.particles_outside);
  if (std::isfinite(s.max_speed)) health_.max_speed = std::max(health_.max_speed, s.max_speed);
  if (std::isfinite(s.wall_penetration_max))
    health_.max_wall_penetration = std::max(health_.max_wall_penetration, s.wall_penetration_max);
  check();
  step_compression_.push_back(last_compression_);
  return s;
}

double RunMonitor::max_compression_from(std::size_t first_step) const {
  double worst = 0;
  for (std::size_t i = first_step; i < step_compression_.size(); ++i)
    worst = std::max(worst, step_compression_[i]);
  return worst;
}

}  // namespace sph::report
