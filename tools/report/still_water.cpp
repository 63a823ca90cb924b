// Still water: a column of height H at rest on the floor of a box whose floor it fills. After it
// settles, the pressure must follow hydrostatics, p = rho0 g (H - y), the bottom must be
// compressed by delta rho / rho0 = g H / k (p = k (rho - rho0)), and nothing should move.
#include <algorithm>
#include <cmath>
#include <limits>
#include <ostream>
#include <random>

#include "validation.h"

#include "sph/time_step_limits.h"

namespace sph::report {

std::string to_string(DtPolicy policy) {
  return policy == DtPolicy::adaptive ? "adaptive" : "fixed";
}

std::string solver_name(double solver) {
  return std::string(choice_name("solver", solver));
}

double apply_dt_policy(DtPolicy policy, const DtScales& scales, double adaptive_step,
                       Parameters& params) {
  if (policy == DtPolicy::adaptive) {
    params.time_step = adaptive_step;
    return 0;
  }
  params.adaptive_time_step = 0;
  if (solver_of(params) == Solver::mueller2003) {
    params.time_step = fixed_time_step(params, scales.h);
    return params.time_step;
  }
  // DFSPH: the CFL step of its adaptive policy (Bender & Koschier 2017, Sect. 4.4: 0.4 d / v_max)
  // at the case's speed scale known in advance, and the explicit terms' limits at rest
  // (time_step_limits.h), held for the whole run.
  const StabilityLimits at_rest = stability_limits(params, scales.h, 0, 0);
  double dt = std::min(at_rest.viscous, at_rest.surface_tension);
  if (scales.speed > 0) dt = std::min(dt, 0.4 * scales.spacing / scales.speed);
  if (params.gravity != 0)
    dt = std::min(dt, std::sqrt(0.8 * scales.spacing / std::abs(params.gravity)));
  const ParameterInfo* range = find_parameter("time_step");
  if (range) dt = std::clamp(dt, range->min, range->max);
  params.time_step = dt;
  return dt;
}

bool take_health(CaseResult& out, const Health& health, long samples) {
  out.health = health;
  if (!health.non_finite && samples > 0) return true;
  out.ok = false;
  out.note = health.non_finite ? "non-finite value" : "no sample after settling";
  out.error = std::numeric_limits<double>::quiet_NaN();
  return false;
}

void flag_body_failures(CaseResult& out, int fluid_inside) {
  if (fluid_inside > 0) out.ok = false, out.note += " fluid inside the body";
  if (out.health.max_outside > 0) out.ok = false, out.note += " particles outside the box";
}

void perturb_positions(Simulation& sim, unsigned seed) {
  if (seed == 0) return;
  std::mt19937 rng(seed);
  std::uniform_int_distribution<int> steps(-4, 4);
  for (auto& x : sim.particles_mutable().position)
    for (int a = 0; a < 3; ++a) {
      const int k = steps(rng);
      for (int i = 0; i < std::abs(k); ++i)
        x[a] = std::nextafter(x[a], k > 0 ? HUGE_VALF : -HUGE_VALF);
    }
}

double CaseResult::measure(const std::string& name) const {
  for (const auto& [key, value] : measures)
    if (key == name) return value;
  return std::numeric_limits<double>::quiet_NaN();
}

CaseResult run_still_water(const StillWaterConfig& config, std::ostream& progress) {
  CaseResult out;
  out.case_name = "still_water";
  out.requested_particles = config.particles;
  out.policy = config.policy;
  out.error_name = "pressure RMS / (rho0 g H)";

  SceneDesc scene;
  scene.name = "report_still_water";
  scene.description = "hydrostatic column filling the floor of its box";
  const float w = static_cast<float>(config.width), h = static_cast<float>(config.height);
  scene.box_size = Eigen::Vector3f(w, 1.5f * h, w);
  const float floor_y = -0.5f * scene.box_size.y();
  scene.blocks.push_back({Eigen::Vector3f(-0.5f * w, floor_y, -0.5f * w),
                          Eigen::Vector3f(0.5f * w, floor_y + h, 0.5f * w),
                          {0, 0, 0}});
  scene.params.particle_count = config.particles;
  scene.params.surface_tension = 0;  // hydrostatics has no surface term: the stage is left out
  scene.params.solver = config.solver;
  scene.params.wall_slip = config.wall_slip;
  out.solver = solver_name(config.solver);

  Simulation sim(scene);
  perturb_positions(sim, config.perturb_seed);
  out.particles = static_cast<int>(sim.particles().size());
  Parameters params = sim.parameters();
  // The column's speed scale: sqrt(g H), the speed of a long wave on its depth (its start-up
  // sloshing).
  const DtScales scales{sim.support_radius(), sim.spacing(),
                        std::sqrt(std::abs(params.gravity) * config.height)};
  out.fixed_dt = apply_dt_policy(config.policy, scales, params.time_step, params);
  sim.set_parameters(params);

  RunMonitor run(sim);
  run.check();
  HydrostaticSetup setup;
  setup.floor_y = floor_y;
  // The fill height the particles represent at rest density: N m / (rho0 W^2). The library's
  // lattice need not fill the block exactly, and the particles spread over the whole floor.
  setup.height = static_cast<double>(out.particles) * sim.particle_mass() /
                 (params.rest_density * config.width * config.width);
  setup.rest_density = params.rest_density;
  setup.gravity = params.gravity;
  setup.stiffness = params.stiffness;
  setup.support = sim.support_radius();
  // About two particle layers per bin at least, and at most 16 bins.
  setup.bins = std::clamp(static_cast<int>(setup.height / (2 * sim.spacing())), 4, 16);
  HydrostaticProfile profile(setup);

  const double end = config.settle_time + config.measure_time;
  double max_speed_late = 0, rms_speed_late = 0;
  long samples = 0;
  double next_report = 0.1;
  while (sim.time() < end - 1e-12) {
    run.step();
    if (run.health().non_finite) break;
    if (sim.time() >= config.settle_time) {
      run.start_late_phase();
      const Particles& p = sim.particles();
      profile.add(p.position, p.pressure, p.density);
      double sum_v2 = 0, vmax = 0;
      for (const auto& v : p.velocity) {
        sum_v2 += v.squaredNorm();
        vmax = std::max(vmax, static_cast<double>(v.norm()));
      }
      max_speed_late = std::max(max_speed_late, vmax);
      rms_speed_late += std::sqrt(sum_v2 / std::max<std::size_t>(1, p.size()));
      ++samples;
    }
    if (sim.time() >= next_report) {
      progress << "  still water " << out.solver << " " << out.particles << " "
               << to_string(config.policy) << ": t = " << sim.time() << " s, wall "
               << run.health().wall_s << " s\n"
               << std::flush;
      next_report += 0.1;
    }
  }
  if (!take_health(out, run.health(), samples)) return out;
  try {
    const auto r = profile.result();
    out.error = r.pressure_rms;
    const double sqrt_gh = std::sqrt(params.gravity * setup.height);
    out.measures = {
        {"fill_height", setup.height},
        {"pressure_rms_interior", r.pressure_rms_interior},
        {"pressure_scale", r.pressure_scale},
        {"pressure_shape_rms", r.pressure_shape_rms},
        {"empty_bins", r.empty_bins},
        {"bottom_compression", r.bottom_compression},
        {"bottom_compression_expected", r.bottom_compression_expected},
        {"bottom_compression_rel_error",
         std::abs(r.bottom_compression - r.bottom_compression_expected) /
             r.bottom_compression_expected},
        {"max_speed_settled", max_speed_late},
        {"rms_speed_settled", rms_speed_late / samples},
        {"max_speed_over_sqrt_gH", max_speed_late / sqrt_gh},
        {"h", sim.support_radius()},
        {"wall_penetration_over_d", out.health.max_wall_penetration / sim.spacing()},
    };
  } catch (const std::exception& e) {
    out.ok = false;
    out.note = e.what();
    out.error = std::numeric_limits<double>::quiet_NaN();
  }
  if (out.health.max_outside > 0) out.ok = false, out.note += " particles outside the box";
  return out;
}

}  // namespace sph::report
