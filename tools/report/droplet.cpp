// Oscillating droplet: a ball of radius R with surface tension and no gravity, started in its
// l = 2 mode from the velocity potential phi = (A/2) (2 z^2 - x^2 - y^2), i.e.
// v = A (-x, -y, 2 z) (divergence-free). Its shape then oscillates at omega^2 = 8 sigma/(rho R^3).
// The shape is tracked by the quadrupole moment of the particle cloud, and omega by a
// least-squares sinusoid fit.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <fstream>
#include <limits>
#include <numbers>
#include <ostream>
#include <stdexcept>
#include <string>

#include "validation.h"

namespace sph::report {

double droplet_omega(double sigma, double rho, double radius) {
  // Rayleigh: omega_l^2 = l (l - 1) (l + 2) sigma / (rho R^3); l = 2 gives 8.
  return std::sqrt(8 * sigma / (rho * radius * radius * radius));
}

CaseResult run_droplet(const DropletConfig& config, std::ostream& progress) {
  CaseResult out;
  out.case_name = "droplet";
  out.requested_particles = config.particles;
  out.policy = config.policy;
  out.error_name = "|omega - omega_th| / omega_th";

  const float r = static_cast<float>(config.radius);
  SceneDesc scene;
  scene.name = "report_droplet";
  scene.description = "l = 2 droplet oscillation without gravity";
  scene.box_size = Eigen::Vector3f::Constant(6 * r);  // walls far from the drop
  scene.spheres.push_back({Eigen::Vector3f::Zero(), r, Eigen::Vector3f::Zero()});
  scene.params.particle_count = config.particles;
  scene.params.gravity = 0;
  scene.params.surface_tension = config.surface_tension;
  scene.params.viscosity = config.viscosity;
  scene.params.stiffness = config.stiffness;
  scene.params.solver = config.solver;
  out.solver = solver_name(config.solver);
  scene.params.support_ratio =
      solver_of(scene.params) == Solver::dfsph ? config.dfsph_support_ratio : config.support_ratio;

  Simulation sim(scene);
  perturb_positions(sim, config.perturb_seed);
  out.particles = static_cast<int>(sim.particles().size());
  const double rho0 = sim.parameters().rest_density;
  const double omega_th = droplet_omega(config.surface_tension, rho0, config.radius);
  const double period = 2 * std::numbers::pi / omega_th;

  // The lattice ball has a staircase surface, and at rest the surface forces pull its outer layer
  // (below rho0, so p = 0 there) inwards: released as it is, that collapse gives the drop far more
  // kinetic energy than the mode and scatters it. So the drop first relaxes at rest with a strong
  // viscosity, then the velocities are replaced by the pure l = 2 mode.
  Particles& p = sim.particles_mutable();
  const auto relax_start = std::chrono::steady_clock::now();
  if (config.relax_periods > 0) {
    Parameters relax = sim.parameters();
    relax.viscosity = config.relax_viscosity;
    relax.time_step = period / 40;
    sim.set_parameters(relax);
    while (sim.time() < config.relax_periods * period) sim.step();
  }
  const double relax_wall =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - relax_start).count();
  out.measures.push_back({"relax_time", sim.time()});
  out.measures.push_back({"relax_wall_s", relax_wall});
  // The surface moves radially by v_r = 2 A R P2(cos theta); its displacement amplitude over R is
  // 2 A / omega, so A = amplitude * omega / 2.
  const float A = static_cast<float>(0.5 * config.amplitude * omega_th);
  Eigen::Vector3f centre = Eigen::Vector3f::Zero();
  for (const auto& x : p.position) centre += x;
  centre /= static_cast<float>(p.size());
  for (std::size_t i = 0; i < p.size(); ++i) {
    const Eigen::Vector3f d = p.position[i] - centre;
    p.velocity[i] = A * Eigen::Vector3f(-d.x(), -d.y(), 2 * d.z());
  }
  const double t0 = sim.time();
  // Kinetic energy left by the relaxation against the mode's: well above 1 means the drop boils
  // (particle-scale motion) and the shape signal is mostly noise.
  double mode_ke = 0;
  for (const auto& v : p.velocity) mode_ke += 0.5 * sim.particle_mass() * v.squaredNorm();
  const double relaxed_ke = sim.last_stats().kinetic_energy;
  // Young-Laplace: the relaxed drop's inner half (r < R/2, away from the surface layer) should
  // carry p = 2 sigma / R.
  {
    double p_sum = 0;
    int inner = 0;
    for (std::size_t i = 0; i < p.size(); ++i)
      if ((p.position[i] - centre).norm() < 0.5 * config.radius) p_sum += p.pressure[i], ++inner;
    const double laplace = 2 * config.surface_tension / config.radius;
    out.measures.push_back({"laplace_pressure_ratio", inner > 0 ? p_sum / inner / laplace : 0.0});
  }
  out.measures.push_back({"relaxed_ke_over_mode_ke", mode_ke > 0 ? relaxed_ke / mode_ke : 0.0});

  Parameters params = sim.parameters();
  params.viscosity = config.viscosity;
  // Adaptive: 200 samples of the shape per period, sub-stepped by the limits.
  // The fixed policy's speed scale (DFSPH): the l = 2 start's largest surface speed, v_r = 2 A R
  // at the poles, A = amplitude omega / 2 (below).
  const DtScales scales{sim.support_radius(), sim.spacing(),
                        config.amplitude * omega_th * config.radius};
  out.fixed_dt = apply_dt_policy(config.policy, scales, period / 200, params);
  sim.set_parameters(params);

  RunMonitor run(sim);
  run.check();
  std::vector<double> t{0.0}, q{quadrupole_deformation(p.position)}, ke{1.0};
  const double end = t0 + config.periods * period;
  double next_report = t0 + period / 2;
  // The drop's drift: the speed of its centre of mass (the mean velocity: the masses are equal),
  // which the l = 2 start sets to zero. The surface force is not pairwise, so it need not stay
  // there (README, "Numerics").
  double drift_max = 0;
  while (sim.time() < end - 1e-12) {
    run.step();
    if (run.health().non_finite) break;
    Eigen::Vector3d mean_v = Eigen::Vector3d::Zero();
    for (const auto& v : sim.particles().velocity) mean_v += v.cast<double>();
    drift_max = std::max(drift_max, mean_v.norm() / static_cast<double>(p.size()));
    t.push_back(sim.time() - t0);
    q.push_back(quadrupole_deformation(sim.particles().position));
    ke.push_back(mode_ke > 0 ? sim.last_stats().kinetic_energy / mode_ke : 0.0);
    if (sim.time() - t0 >= 0.5 * (end - t0)) run.start_late_phase();
    if (sim.time() >= next_report) {
      progress << "  droplet " << out.solver << " " << out.particles << " "
               << to_string(config.policy) << ": t = " << (sim.time() - t0) / period
               << " periods, wall " << run.health().wall_s << " s\n"
               << std::flush;
      next_report += period / 2;
    }
  }
  if (!config.series_csv.empty()) {
    std::ofstream csv(config.series_csv);
    if (!csv) throw std::runtime_error("cannot write " + config.series_csv);
    csv << "t_over_T,q,ke_over_mode_ke\n";
    for (std::size_t i = 0; i < t.size(); ++i)
      csv << t[i] / period << ',' << q[i] << ',' << ke[i] << '\n';
  }
  out.health = run.health();
  out.health.wall_s += relax_wall;  // the run's cost includes its preparation
  double ke_mean = 0;               // over the samples after the start (ke[0] = 1 by definition)
  for (std::size_t i = 1; i < ke.size(); ++i) ke_mean += ke[i] / double(ke.size() - 1);
  out.measures.push_back({"run_ke_over_mode_ke", ke_mean});
  out.measures.push_back({"run_ke_max_over_mode_ke", *std::max_element(ke.begin(), ke.end())});
  out.measures.push_back({"drift_speed_max", drift_max});
  out.measures.push_back({"omega_theory", omega_th});
  out.measures.push_back({"h", sim.support_radius()});
  if (out.health.non_finite || t.size() < 8) {
    out.ok = false;
    out.note = "non-finite value or too few samples";
    out.error = std::numeric_limits<double>::quiet_NaN();
    return out;
  }
  // Search 0.3..4 omega_th; the run spans `periods` theoretical periods, so even the lowest
  // candidate completes about one period inside it.
  const auto fit = fit_oscillation(t, q, 0.3 * omega_th, 4.0 * omega_th);
  out.error = std::abs(fit.omega - omega_th) / omega_th;
  out.measures.push_back({"omega_measured", fit.omega});
  out.measures.push_back({"fit_r_squared", fit.r_squared});
  out.measures.push_back({"deformation_amplitude", fit.amplitude});
  if (fit.r_squared < 0.5) out.note = "poor sinusoid fit (R^2 < 0.5): frequency unreliable";
  if (out.measure("run_ke_over_mode_ke") > 10)
    out.note += std::string(out.note.empty() ? "" : "; ") +
                "kinetic energy over 10x the mode's: the drop boils";
  if (out.health.max_outside > 0) out.ok = false, out.note += " particles outside the box";
  return out;
}

}  // namespace sph::report
