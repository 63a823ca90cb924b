// sph-run: steps the simulation without any network and prints its progress.
#include <CLI/CLI.hpp>
#include <algorithm>
#include <cstdio>
#include <exception>
#include <map>
#include <string>
#include <vector>

#include "scene_loader.h"
#include "server_parameters.h"
#include "sph/simulation.h"

int main(int argc, char** argv) {
  CLI::App app{"sph-run: step the SPH simulation and print its progress (no network)"};
  long steps = 0;
  double seconds = 0;
  long particles = 0;
  int every = 10;
  std::string scene_file;
  std::vector<std::string> overrides;
  app.add_option("--steps", steps, "number of steps (user time steps) to run")
      ->check(CLI::NonNegativeNumber);
  app.add_option("--seconds", seconds, "simulated seconds to run (default 2 when no --steps)")
      ->check(CLI::NonNegativeNumber);
  app.add_option("--particles", particles, "particle count (overrides the scene)")
      ->check(CLI::Range(1L, 1'000'000L));
  app.add_option("--scene", scene_file,
                 "scene file (JSON); default: the built-in dam break (under DFSPH)")
      ->check(CLI::ExistingFile);
  app.add_option("--set", overrides,
                 "override a parameter of the scene: name=value (repeatable; a choice by its "
                 "name, e.g. solver=dfsph)");
  app.add_option("--every", every, "print one line every N steps")->check(CLI::PositiveNumber);
  CLI11_PARSE(app, argc, argv);
  std::setvbuf(stdout, nullptr, _IOLBF, 0);  // progress shows up at once, even through a pipe

  try {
    sph::SceneDesc scene =
        scene_file.empty() ? sph::builtin_scene() : sph::load_scene_file(scene_file);
    if (!overrides.empty()) {
      std::map<std::string, double> values;
      sph::server::ServerParameters unused;
      auto err = sph::server::parse_assignments(overrides, values);
      if (!err) err = sph::server::apply_values(values, scene.params, unused);
      if (err) throw std::runtime_error("--set " + *err);
    }
    if (particles > 0) scene.params.particle_count = double(particles);
    sph::Simulation sim(scene);
    if (steps == 0 && seconds == 0) seconds = 2;
    std::printf("scene %s: %zu particles, d = %.4f m, h = %.4f m, m = %.4g kg\n",
                scene.name.c_str(), sim.particles().size(), sim.spacing(), sim.support_radius(),
                sim.particle_mass());
    std::printf("stages: %s%s\n", scene.params.viscosity > 0 ? "viscosity " : "",
                scene.params.surface_tension > 0 ? "surface-tension" : "");
    const bool dfsph = sph::choice_name("solver", scene.params.solver) == "dfsph";
    std::printf("solver %s\n",
                std::string(sph::choice_name("solver", scene.params.solver)).c_str());
    std::printf("%8s %9s %10s %4s %10s %10s %9s %9s %6s %5s%s\n", "frame", "time_s", "dt_s", "sub",
                "rho_err", "rho_errmax", "vmax_m/s", "ms/step", "guard", "out",
                dfsph ? "  it_div it_rho  err_div  err_rho capped" : "");
    int inside_max = 0;
    long projections = 0;
    double deepest = 0;
    for (long k = 0; (steps > 0 && k < steps) || (steps == 0 && sim.time() < seconds); ++k) {
      const sph::StepStats& s = sim.step();
      inside_max = std::max(inside_max, s.body_inside);
      projections += s.body_corrections;
      deepest = std::max(deepest, s.body_penetration_max);
      if (sim.frame() % every == 0) {
        std::printf("%8llu %9.4f %10.3g %4d %10.4f %10.4f %9.4f %9.2f %6llu %5d",
                    (unsigned long long)sim.frame(), sim.time(), s.dt / s.substeps, s.substeps,
                    s.density_error_mean, s.density_error_max, s.max_speed, s.wall_ms,
                    (unsigned long long)s.guard_events, s.particles_outside);
        if (dfsph)
          std::printf(" %7.1f %6.1f %8.2g %8.2g %6d", double(s.divergence_iterations) / s.substeps,
                      double(s.density_iterations) / s.substeps, s.solver_divergence_error,
                      s.solver_density_error, s.iteration_cap_hits);
        std::printf("\n");
      }
    }
    // Solid bodies (docs/design.md, "Solid bodies"): the fluid kept out of them, and the last
    // sub-step's pressure force on each.
    for (std::size_t b = 0; b < sim.body_forces().size(); ++b) {
      const Eigen::Vector3f f = sim.body_forces()[b].force;
      std::printf("body %zu (%s): force [%.4g, %.4g, %.4g] N\n", b,
                  std::string(sph::to_string(scene.bodies[b].shape)).c_str(), f.x(), f.y(), f.z());
    }
    if (!scene.bodies.empty())
      std::printf(
          "bodies: most particles inside after a step %d, projections %ld, deepest %.3g d\n",
          inside_max, projections, deepest / sim.spacing());
  } catch (const std::exception& e) {
    std::fprintf(stderr, "sph-run: %s\n", e.what());
    return 1;
  }
  return 0;
}
