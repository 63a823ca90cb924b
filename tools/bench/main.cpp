// sph-bench: runs the dam break (pressure, viscosity, gravity; surface tension only when asked)
// for a fixed number of steps at 10k, 50k and 100k particles and prints particle-steps per
// second and the time per stage. Figures are wall-clock on a possibly shared machine: run it
// with OMP_NUM_THREADS set and report the load alongside.
#include <omp.h>
#include <time.h>

#include <CLI/CLI.hpp>
#include <array>
#include <chrono>
#include <cstdio>
#include <exception>
#include <fstream>
#include <string>
#include <vector>

#include "sph/simulation.h"

namespace {

struct Result {
  std::size_t particles = 0;
  int steps = 0;
  long substeps = 0;
  double seconds = 0;
  double cpu_seconds = 0;  // CPU time of the process (all threads) over the timed steps
  std::array<double, sph::kStageCount> stage_ms{};
  long density_iterations = 0, divergence_iterations = 0, cap_hits = 0;  // DFSPH's solves
};

// CPU seconds of the whole process, all threads: on a shared machine the wall time includes the
// time the threads waited for a core, the CPU time does not.
double process_cpu_seconds() {
  timespec t{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  return double(t.tv_sec) + 1e-9 * double(t.tv_nsec);
}

double load_average() {
  std::ifstream f("/proc/loadavg");
  double l = -1;
  f >> l;
  return l;
}

Result run(long particles, int steps, int warmup, bool surface_tension, double solver) {
  sph::SceneDesc scene = sph::default_scene();
  scene.params.particle_count = double(particles);
  scene.params.solver = solver;
  scene.params.surface_tension = surface_tension ? 0.0728 : 0.0;
  sph::Simulation sim(scene);
  for (int k = 0; k < warmup; ++k) sim.step();  // let the column start to fall
  Result r;
  r.particles = sim.particles().size();
  r.steps = steps;
  const double cpu0 = process_cpu_seconds();
  const auto t0 = std::chrono::steady_clock::now();
  for (int k = 0; k < steps; ++k) {
    const sph::StepStats& s = sim.step();
    r.substeps += s.substeps;
    for (int i = 0; i < sph::kStageCount; ++i) r.stage_ms[i] += s.stage_ms[i];
    r.density_iterations += s.density_iterations;
    r.divergence_iterations += s.divergence_iterations;
    r.cap_hits += s.iteration_cap_hits;
  }
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  r.cpu_seconds = process_cpu_seconds() - cpu0;
  return r;
}

// The built-in scene as a user gets it (builtin_scene(), its parameters), stepped for `seconds`
// of simulated time: simulated over wall seconds, sub-steps and solver iterations per second.
int run_realtime(double seconds, bool json, const std::string& solver_name) {
  sph::SceneDesc scene = sph::builtin_scene();
  if (!solver_name.empty()) scene.params.solver = double(solver_name == "dfsph");
  sph::Simulation sim(scene);
  long substeps = 0, iterations = 0;
  const auto t0 = std::chrono::steady_clock::now();
  while (sim.time() < seconds - 1e-9) {
    const sph::StepStats& s = sim.step();
    substeps += s.substeps;
    iterations += s.density_iterations + s.divergence_iterations;
    if (s.dt <= 0) break;  // nothing advanced: the guard gave up (reported by dt)
  }
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const double simulated = sim.time();
  const std::string solver(sph::choice_name("solver", sim.parameters().solver));
  if (json) {
    std::printf(
        "{\"scene\": \"%s\", \"solver\": \"%s\", \"particles\": %zu, \"simulated_s\": %.4f, "
        "\"wall_s\": %.3f, \"realtime_factor\": %.4f, \"substeps_per_s\": %.1f, "
        "\"solver_iterations_per_s\": %.1f, \"threads\": %d, \"load_average\": %.2f}\n",
        scene.name.c_str(), solver.c_str(), sim.particles().size(), simulated, wall,
        simulated / wall, double(substeps) / wall, double(iterations) / wall, omp_get_max_threads(),
        load_average());
  } else {
    std::printf(
        "%s, %s, %zu particles, %d threads, load average %.2f: %.3f s simulated in %.2f s wall, "
        "realtime_factor %.4f, %.1f sub-steps/s, %.1f solver iterations/s\n",
        scene.name.c_str(), solver.c_str(), sim.particles().size(), omp_get_max_threads(),
        load_average(), simulated, wall, simulated / wall, double(substeps) / wall,
        double(iterations) / wall);
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"sph-bench: SPH dam-break throughput (particle-steps/s) and time per stage"};
  std::vector<long> sizes{10000, 50000, 100000};
  long particles = 0;
  int steps = 5, warmup = 2;
  bool json = false, surface_tension = false;
  app.add_option("--particles", particles, "run one size only")->check(CLI::Range(1L, 1000000L));
  app.add_option("--steps", steps, "user time steps per run (each is several sub-steps)")
      ->check(CLI::PositiveNumber);
  app.add_option("--warmup", warmup, "steps before timing")->check(CLI::NonNegativeNumber);
  app.add_flag("--json", json, "one JSON object per run");
  app.add_flag("--surface-tension", surface_tension, "include the colour-field stage");
  std::string solver;
  app.add_option("--solver", solver, "pressure solver (default: the scene's)")
      ->check(CLI::IsMember({"mueller2003", "dfsph"}));
  bool realtime = false;
  double seconds = 1.0;
  app.add_flag("--realtime", realtime,
               "run the built-in scene as a user gets it and print realtime_factor");
  app.add_option("--seconds", seconds, "simulated seconds for --realtime")
      ->check(CLI::Range(1e-3, 100.0));
  CLI11_PARSE(app, argc, argv);
  if (realtime) {
    try {
      return run_realtime(seconds, json, solver);
    } catch (const std::exception& e) {
      std::fprintf(stderr, "sph-bench: %s\n", e.what());
      return 1;
    }
  }
  const double solver_value =
      solver.empty() ? sph::default_scene().params.solver : double(solver == "dfsph");
  if (particles > 0) sizes = {particles};

  try {
    if (!json)
      std::printf("dam break, h = 2 d, solver %s, %d threads, load average %.2f\n",
                  std::string(sph::choice_name("solver", solver_value)).c_str(),
                  omp_get_max_threads(), load_average());
    for (long n : sizes) {
      const Result r = run(n, steps, warmup, surface_tension, solver_value);
      // A particle-step is one particle advanced by one sub-step (one pass of the pipeline).
      const double rate = double(r.particles) * double(r.substeps) / r.seconds;
      const double per = 1.0 / double(r.substeps);
      auto ms = [&](sph::Stage s) { return r.stage_ms[int(s)] * per; };
      // Every stage of the pipeline by its name (a stage the run left out shows 0), and the
      // DFSPH solves' corrections per sub-step.
      std::string stages_json, stages_text;
      for (int i = 0; i < sph::kStageCount; ++i) {
        const auto stage = sph::Stage(i);
        const std::string name(sph::to_string(stage));
        char buf[96];
        std::snprintf(buf, sizeof buf, "%s\"%s\": %.3f", i ? ", " : "", name.c_str(), ms(stage));
        stages_json += buf;
        if (r.stage_ms[i] > 0) {
          std::snprintf(buf, sizeof buf, "  %s %.2f", name.c_str(), ms(stage));
          stages_text += buf;
        }
      }
      const double density_it = double(r.density_iterations) * per;
      const double divergence_it = double(r.divergence_iterations) * per;
      if (json) {
        std::printf(
            "{\"particles\": %zu, \"solver\": \"%s\", \"steps\": %d, \"substeps\": %ld, "
            "\"seconds\": %.4f, \"particle_steps_per_s\": %.0f, \"cpu_seconds\": %.4f, "
            "\"particle_steps_per_cpu_s\": %.0f, \"threads\": %d, \"load_average\": %.2f, "
            "\"ms_per_substep\": {%s}, \"density_iterations_per_substep\": %.2f, "
            "\"divergence_iterations_per_substep\": %.2f, \"iteration_cap_hits\": %ld}\n",
            r.particles, std::string(sph::choice_name("solver", solver_value)).c_str(), r.steps,
            r.substeps, r.seconds, rate, r.cpu_seconds,
            double(r.particles) * double(r.substeps) / r.cpu_seconds, omp_get_max_threads(),
            load_average(), stages_json.c_str(), density_it, divergence_it, r.cap_hits);
      } else {
        std::printf(
            "%7zu particles  %4ld sub-steps  %8.3f s  %11.0f particle-steps/s   ms per "
            "sub-step:%s\n",
            r.particles, r.substeps, r.seconds, rate, stages_text.c_str());
        if (r.density_iterations + r.divergence_iterations > 0)
          std::printf(
              "         DFSPH per sub-step: %.2f density and %.2f divergence corrections, "
              "%ld solves at the iteration cap\n",
              density_it, divergence_it, r.cap_hits);
      }
      std::fflush(stdout);
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "sph-bench: %s\n", e.what());
    return 1;
  }
  return 0;
}
