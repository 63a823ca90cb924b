// Archimedes: a fixed body fully under still water feels the weight of the water it displaces,
// rho0 g V. The body is a static one (server/sim/bodies.h; docs/design.md, "Solid bodies"): the
// fluid's force on it is the reaction of the boundary particles' pressure and viscous pairs.
#include <cmath>
#include <numbers>
#include <ostream>

#include "measures.h"
#include "validation.h"

namespace sph::report {

const char* submerged_case_name(BodyShape shape) {
  switch (shape) {
    case BodyShape::box:
      return "submerged_box";
    case BodyShape::sphere:
      return "submerged_sphere";
    case BodyShape::capsule:
      return "submerged_capsule";
    case BodyShape::mesh:
      break;
  }
  return "submerged_mesh";
}

CaseResult run_submerged_body(const SubmergedBodyConfig& config, std::ostream& progress) {
  CaseResult out;
  out.case_name = submerged_case_name(config.shape);
  out.requested_particles = config.particles;
  out.policy = config.policy;
  out.error_name = "|F / (rho0 g V) - 1|";
  out.solver = solver_name(config.solver);

  SceneDesc scene;
  scene.name = "report_" + out.case_name;
  scene.description = "a fixed body fully under still water";
  const float w = float(config.tank_width), top = float(config.water_top);
  scene.box_size = Eigen::Vector3f(w, float(config.tank_height), w);
  const float floor_y = -0.5f * scene.box_size.y();
  scene.blocks.push_back({Eigen::Vector3f(-0.5f * w, floor_y, -0.5f * w),
                          Eigen::Vector3f(0.5f * w, top, 0.5f * w), Eigen::Vector3f::Zero()});
  BodyDesc body;
  body.shape = config.shape;
  body.position = {0, float(config.centre_y), 0};
  const double pi = std::numbers::pi, r = config.radius;
  double volume = 0;
  switch (config.shape) {
    case BodyShape::sphere:
      body.radius = float(r);
      volume = 4.0 / 3.0 * pi * r * r * r;
      break;
    case BodyShape::capsule:
      body.radius = float(r);
      body.half_length = float(config.half_length);
      volume = 4.0 / 3.0 * pi * r * r * r + pi * r * r * 2 * config.half_length;
      break;
    default:  // a cube of edge 2 r
      body.shape = BodyShape::box;
      body.half_extents = Eigen::Vector3f::Constant(float(r));
      volume = 8 * r * r * r;
      break;
  }
  scene.bodies = {body};
  scene.params.particle_count = config.particles;
  scene.params.surface_tension = 0;
  scene.params.rest_density = config.rest_density;
  scene.params.solver = config.solver;

  Simulation sim(scene);
  perturb_positions(sim, config.perturb_seed);
  out.particles = int(sim.particles().size());
  Parameters params = sim.parameters();
  const DtScales scales{sim.support_radius(), sim.spacing(),
                        std::sqrt(std::abs(params.gravity) * (top - floor_y))};
  out.fixed_dt = apply_dt_policy(config.policy, scales, params.time_step, params);
  sim.set_parameters(params);

  const double weight = sim.parameters().rest_density * std::abs(params.gravity) * volume;
  RunMonitor run(sim);
  run.check();
  double sum = 0, sum2 = 0, side = 0;
  long samples = 0;
  int inside = 0;
  double next_report = 0.4;
  while (sim.time() < config.end_time - 1e-12) {
    inside += run.step().body_inside;
    if (run.health().non_finite) break;
    if (sim.time() >= config.settle_time) {
      run.start_late_phase();
      const Eigen::Vector3f f = sim.body_forces().at(0).force;
      sum += f.y();
      sum2 += double(f.y()) * f.y();
      side = std::max(side, double(Eigen::Vector2f(f.x(), f.z()).norm()));
      ++samples;
    }
    if (sim.time() >= next_report) {
      progress << "  " << out.case_name << " " << out.solver << " " << out.particles
               << ": t = " << sim.time() << " s, wall " << run.health().wall_s << " s\n"
               << std::flush;
      next_report += 0.4;
    }
  }
  if (!take_health(out, run.health(), samples)) return out;
  const double mean = sum / double(samples);
  const double spread = std::sqrt(std::max(0.0, sum2 / double(samples) - mean * mean));
  out.error = std::abs(mean / weight - 1);
  out.measures = {
      {"force_over_weight", mean / weight},
      {"force_std_over_weight", spread / weight},
      {"sideways_force_max_over_weight", side / weight},
      {"displaced_weight_n", weight},
      {"size_over_d", config.radius / sim.spacing()},
      {"fluid_inside_body", double(inside)},
      {"h", sim.support_radius()},
  };
  flag_body_failures(out, inside);
  return out;
}

}  // namespace sph::report
