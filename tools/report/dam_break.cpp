// Dam break after Martin & Moyce (1952): a column a wide and 2a high at the back wall of a tank
// tank_length * a long collapses; the front position Z = x / a against T = t sqrt(2 g / a) is
// compared with their measurements (RMS of Z over the data's T range).
#include <cmath>
#include <fstream>
#include <limits>
#include <ostream>
#include <stdexcept>

#include "validation.h"

namespace sph::report {

CaseResult run_dam_break(const DamBreakConfig& config, std::ostream& progress,
                         DamBreakSeries* series_out) {
  CaseResult out;
  out.case_name = "dam_break";
  out.requested_particles = config.particles;
  out.policy = config.policy;
  out.error_name = "front RMS of Z = x/a";

  const Reference ref = read_reference_csv(config.reference_csv);

  const float a = static_cast<float>(config.a);
  SceneDesc scene;
  scene.name = "report_dam_break";
  scene.description = "Martin & Moyce 1:2 column";
  scene.box_size = Eigen::Vector3f(static_cast<float>(config.tank_length) * a,
                                   static_cast<float>(config.tank_height) * a,
                                   static_cast<float>(config.depth) * a);
  const Eigen::Vector3f lo = -0.5f * scene.box_size;
  scene.blocks.push_back({lo, Eigen::Vector3f(lo.x() + a, lo.y() + 2 * a, -lo.z()), {0, 0, 0}});
  scene.params.particle_count = config.particles;
  scene.params.stiffness = config.stiffness;
  scene.params.viscosity = config.viscosity;
  scene.params.solver = config.solver;
  out.solver = solver_name(config.solver);
  scene.params.wall_slip = config.wall_slip;
  // Weber number rho v^2 a / sigma ~ 2000 for water at this size: surface tension is negligible,
  // and leaving it out skips the colour-field stage.
  scene.params.surface_tension = 0;

  Simulation sim(scene);
  perturb_positions(sim, config.perturb_seed);
  out.particles = static_cast<int>(sim.particles().size());
  const double g = sim.parameters().gravity;
  const double time_scale = std::sqrt(2 * g / config.a);  // T = t * time_scale
  Parameters params = sim.parameters();
  // Adaptive: one output interval per step, sub-stepped by the stability limits.
  // The fixed policy's speed scale (DFSPH): the front speed of an ideal dam break of depth 2a,
  // 2 sqrt(g 2a) (Ritter 1892).
  const DtScales scales{sim.support_radius(), sim.spacing(), 2 * std::sqrt(g * 2 * config.a)};
  out.fixed_dt = apply_dt_policy(config.policy, scales, config.output_dT / time_scale, params);
  sim.set_parameters(params);

  // Band and gap of the front measure: two particle spacings, so that one or two spray particles
  // ahead of the surge do not count. The particle's own extent, half its cell along the measure's
  // axis (the column's faces are cell faces: fluid_fill), is added to its centre.
  const double d = sim.spacing();
  const double band = 2 * d, gap = 2 * d;
  const double half_x = 0.5 * sim.cell().x(), half_y = 0.5 * sim.cell().y();
  DamBreakSeries series;
  auto sample = [&] {
    const auto& pos = sim.particles().position;
    const double front = front_position(pos, lo.x(), lo.y(), band, gap) + half_x;
    const double height = height_at_wall(pos, lo.x(), lo.y(), band, gap) + half_y;
    series.T.push_back(sim.time() * time_scale);
    series.Z.push_back(front / config.a);
    series.H.push_back(height / (2 * config.a));
  };

  RunMonitor run(sim);
  run.check();
  sample();
  const double end_t = config.end_T / time_scale;
  double next_sample = config.output_dT, next_report = 1.0;
  while (sim.time() < end_t - 1e-12) {
    run.step();
    if (run.health().non_finite) break;
    const double T = sim.time() * time_scale;
    if (T >= next_sample - 1e-9) {
      sample();
      while (next_sample <= T + 1e-9) next_sample += config.output_dT;
    }
    if (T >= config.end_T / 2) run.start_late_phase();
    if (T >= next_report) {
      progress << "  dam break " << out.solver << " " << out.particles << " "
               << to_string(config.policy) << ": T = " << T << ", Z = " << series.Z.back()
               << ", wall " << run.health().wall_s << " s\n"
               << std::flush;
      next_report += 1.0;
    }
  }
  out.health = run.health();
  out.measures = {{"h", sim.support_radius()},
                  {"spacing", d},
                  {"final_T", sim.time() * time_scale},
                  {"wall_penetration_over_d", out.health.max_wall_penetration / d}};
  if (out.health.non_finite) {
    out.ok = false;
    out.note = "non-finite value at T = " + std::to_string(sim.time() * time_scale);
  }
  if (out.health.max_outside > 0) out.ok = false, out.note += " particles outside the box";
  try {
    out.error = rms_against_reference(series.T, series.Z, ref.t, ref.z);
    const double z_end = interpolate(series.T, series.Z, ref.t.back());
    out.measures.push_back({"Z_at_last_reference_T", z_end});
    out.measures.push_back({"Z_reference_last", ref.z.back()});
    // The front's lead over the data, and what is left after it (issue 14: the front's speed can
    // be right while its start is early), on Martin & Moyce's T.
    const TimeShiftFit shift = best_time_shift(series.T, series.Z, ref.t, ref.z);
    out.measures.push_back({"time_shift", shift.shift});
    out.measures.push_back({"rms_after_shift", shift.rms});
    // The front speed dZ/dT: least-squares slopes over the data's T range.
    out.measures.push_back(
        {"front_speed", fitted_slope(series.T, series.Z, ref.t.front(), ref.t.back())});
    out.measures.push_back(
        {"front_speed_reference", fitted_slope(ref.t, ref.z, ref.t.front(), ref.t.back())});
  } catch (const std::exception& e) {
    out.ok = false;
    out.note += std::string(" ") + e.what();
    out.error = std::numeric_limits<double>::quiet_NaN();
  }

  if (!config.series_csv.empty()) {
    std::ofstream csv(config.series_csv);
    if (!csv) throw std::runtime_error("cannot write " + config.series_csv);
    csv << "T,Z,H\n";
    for (std::size_t i = 0; i < series.T.size(); ++i)
      csv << series.T[i] << ',' << series.Z[i] << ',' << series.H[i] << '\n';
  }
  if (series_out) *series_out = std::move(series);
  return out;
}

}  // namespace sph::report
