// Floating box: a box of half the water's density released into still water settles with its
// draft at half its height (Archimedes: rho_b H = rho0 draft). The box is a dynamic body
// (server/sim/bodies.h; docs/design.md, "Solid bodies"): gravity, the fluid's pressure and viscous
// forces and the equal and opposite force on the fluid.
#include <algorithm>
#include <cmath>
#include <limits>
#include <ostream>

#include "measures.h"
#include "validation.h"

namespace sph::report {

namespace {

// The lowest corner of a box body, m.
double lowest_corner(const BodyState& s) {
  double low = std::numeric_limits<double>::infinity();
  const Eigen::Matrix3f r = s.orientation.toRotationMatrix();
  const Eigen::Vector3f h = s.desc.scale * s.desc.half_extents;
  for (int c = 0; c < 8; ++c) {
    const Eigen::Vector3f corner(c & 1 ? h.x() : -h.x(), c & 2 ? h.y() : -h.y(),
                                 c & 4 ? h.z() : -h.z());
    low = std::min(low, double((s.position + r * corner).y()));
  }
  return low;
}

}  // namespace

CaseResult run_floating_box(const FloatingBoxConfig& config, std::ostream& progress) {
  CaseResult out;
  out.case_name = "floating_box";
  out.requested_particles = config.particles;
  out.policy = config.policy;
  out.error_name = "|draft / expected draft - 1|";
  out.solver = solver_name(config.solver);

  SceneDesc scene;
  scene.name = "report_floating_box";
  scene.description = "a box of density rho_b released into still water";
  const float w = float(config.tank_width), depth = float(config.depth);
  scene.box_size = Eigen::Vector3f(w, 2 * depth, w);
  const float floor_y = -depth;
  scene.blocks.push_back({Eigen::Vector3f(-0.5f * w, floor_y, -0.5f * w),
                          Eigen::Vector3f(0.5f * w, 0, 0.5f * w), Eigen::Vector3f::Zero()});
  const float hw = float(config.half_width), hh = float(config.half_height);
  const double expected = config.density / config.rest_density * 2 * hh;
  BodyDesc box;
  box.shape = BodyShape::box;
  box.kind = BodyKind::dynamic;
  box.density = float(config.density);
  box.half_extents = Eigen::Vector3f(hw, hh, hw);
  // Released with its bottom at (1 - lift) of the expected draft under the still surface (y = 0).
  box.position = {0, float(-(1 - config.lift) * expected) + hh, 0};
  scene.bodies = {box};
  scene.params.particle_count = config.particles;
  scene.params.surface_tension = 0;
  scene.params.rest_density = config.rest_density;
  scene.params.solver = config.solver;

  Simulation sim(scene);
  perturb_positions(sim, config.perturb_seed);
  out.particles = int(sim.particles().size());
  Parameters params = sim.parameters();
  // Speed scale: the box's fall from its release, sqrt(2 g lift draft), with the long wave's.
  const DtScales scales{sim.support_radius(), sim.spacing(),
                        std::sqrt(std::abs(params.gravity) * config.depth)};
  out.fixed_dt = apply_dt_policy(config.policy, scales, params.time_step, params);
  sim.set_parameters(params);

  const Eigen::Vector3f tank = sim.scene().box_size;
  const double fluid_mass = double(sim.particle_mass()) * double(sim.particles().size());
  const double rho0 = sim.parameters().rest_density, g = std::abs(params.gravity);
  const float d = sim.spacing(), gauge_keep_out = 0.5f * w - 4.5f * d;
  RunMonitor run(sim);
  run.check();
  double sum = 0, sum2 = 0, gauge_sum = 0, zero_sum = 0, slope_sum = 0,
         lowest = std::numeric_limits<double>::infinity(), speed_max = 0, tilt_max = 0;
  long samples = 0, fits = 0;
  int inside = 0;
  double next_report = 0.2;
  while (sim.time() < config.end_time - 1e-12) {
    inside += run.step().body_inside;
    if (run.health().non_finite) break;
    const BodyState s = sim.bodies().at(0);
    const double low = lowest_corner(s);
    lowest = std::min(lowest, low);
    if (sim.time() >= config.settle_time) {
      run.start_late_phase();
      // The draft: the still level the water's mass gives (M / rho0 and the box's submerged
      // part, an upright box of cross-section 4 hw^2 and height 2 hh) less the box's lowest
      // corner: Archimedes' draft is measured from that level (measures.h: mass_level).
      const double draft =
          mass_level(fluid_mass, rho0, tank, low,
                     [&](double z) { return 4.0 * hw * hw * std::min(z, 2.0 * hh); }) -
          low;
      sum += draft;
      sum2 += draft * draft;
      // Beside it, as a gauge at the walls would read it: the top particles' height plus d/2
      // within 4.5 d of the walls; and the zero of the pressure fitted there, with its slope.
      const double gauge = surface_level(sim.particles().position, tank, d, gauge_keep_out);
      gauge_sum += gauge - low;
      const HydrostaticFit fit =
          wall_pressure_fit(sim.particles().position, sim.particles().pressure, tank, d,
                            gauge_keep_out, gauge - 2 * d);
      if (fit.points > 2 && fit.slope > 0) {
        zero_sum += fit.zero - low;
        slope_sum += fit.slope / (rho0 * g);
        ++fits;
      }
      speed_max = std::max(speed_max, double(s.velocity.norm()));
      // The tilt: the angle between the box's own up axis and the world's.
      const Eigen::Vector3f up = s.orientation * Eigen::Vector3f::UnitY();
      tilt_max = std::max(tilt_max, std::acos(std::clamp(double(up.y()), -1.0, 1.0)) * 180 / M_PI);
      ++samples;
    }
    if (sim.time() >= next_report) {
      progress << "  floating box " << out.solver << " " << out.particles << ": t = " << sim.time()
               << " s, wall " << run.health().wall_s << " s\n"
               << std::flush;
      next_report += 0.2;
    }
  }
  if (!take_health(out, run.health(), samples)) return out;
  const double mean = sum / double(samples);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double spread = std::sqrt(std::max(0.0, sum2 / double(samples) - mean * mean));
  out.error = std::abs(mean / expected - 1);
  out.measures = {
      {"draft_over_expected", mean / expected},
      {"draft_m", mean},
      {"draft_std_over_expected", spread / expected},
      {"gauge_draft_over_expected", gauge_sum / double(samples) / expected},
      {"pressure_zero_draft_over_expected", fits > 0 ? zero_sum / double(fits) / expected : nan},
      {"wall_pressure_slope_over_rho0_g", fits > 0 ? slope_sum / double(fits) : nan},
      {"expected_draft_m", expected},
      {"draft_over_d", mean / sim.spacing()},
      {"box_speed_max_settled", speed_max},
      {"tilt_max_settled_deg", tilt_max},
      {"lowest_over_floor_m", lowest - floor_y},
      {"fluid_inside_body", double(inside)},
      {"h", sim.support_radius()},
  };
  flag_body_failures(out, inside);
  return out;
}

}  // namespace sph::report
