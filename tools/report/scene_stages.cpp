#include "scene_stages.h"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <numbers>
#include <ostream>
#include <stdexcept>

#include "scene_loader.h"
#include "server_parameters.h"
#include "sph/surface_mesh.h"

namespace sph::report {

namespace {

constexpr int kWarmupSteps = 2;  // first steps allocate buffers; not timed

double median(std::vector<double> v) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  const std::size_t m = v.size() / 2;
  return v.size() % 2 ? v[m] : 0.5 * (v[m - 1] + v[m]);
}

// One variant being timed: its simulation and every step's figures.
struct Timed {
  Simulation sim;
  StageTiming t;
  std::vector<double> step_ms, substep_ms, substeps;
  std::array<std::vector<double>, kStageCount> stage_ms;

  Timed(const SceneDesc& scene, const std::string& variant) : sim(scene) {
    t.scene = scene.name;
    t.variant = variant;
    t.particles = static_cast<int>(sim.particles().size());
    t.sigma = scene.params.surface_tension;
    t.mu = scene.params.viscosity;
    t.rotation = scene.params.rotation_speed;
  }
  void step(bool record) {
    const StepStats& s = sim.step();
    if (!record) return;
    step_ms.push_back(s.wall_ms);
    substeps.push_back(s.substeps);
    substep_ms.push_back(s.substeps > 0 ? s.wall_ms / s.substeps : 0);
    for (int k = 0; k < kStageCount; ++k) {
      t.ran[k] = t.ran[k] || s.stage_ran[k];
      stage_ms[k].push_back(s.stage_ms[k]);
    }
  }
  // Medians over the steps: one step slowed by another job on the machine does not count.
  StageTiming finish() {
    t.steps = static_cast<int>(step_ms.size());
    t.ms_per_step = median(step_ms);
    t.ms_per_substep = median(substep_ms);
    t.substeps_per_step = median(substeps);
    for (int k = 0; k < kStageCount; ++k) {
      t.stage_ms_per_step[k] = median(stage_ms[k]);
      for (double ms : stage_ms[k]) t.stage_ms_total[k] += ms;
    }
    t.mesh_ms = time_mesh();
    return t;
  }
  // The server's mesh stage on the final state, best of three builds (the first allocates), at
  // the server table's default grid spacing (server/server_parameters.h).
  double time_mesh() {
    SurfaceMeshSettings settings;
    settings.support_radius = sim.support_radius();
    settings.spacing = sim.spacing();
    settings.grid_spacing =
        static_cast<float>(server::ServerParameters{}.mesh_spacing) * sim.support_radius();
    settings.box_size = sim.scene().box_size;
    settings.orientation = sim.orientation();
    SurfaceMesher mesher;
    SurfaceMesh mesh;
    double best = 1e300;
    for (int i = 0; i < 3; ++i) {
      const auto start = std::chrono::steady_clock::now();
      mesher.build(sim.particles().position_data(), sim.particles().size(), settings, mesh);
      best = std::min(
          best, std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start)
                    .count());
    }
    return best;
  }
};

// The variant's optional terms by their effect.
void measure_effects(StageTiming& t, const SceneDesc& variant) {
  const Parameters& p = variant.params;
  if (p.surface_tension > 0)
    t.surface_accel_rms = measure_term_effect(variant, Term::surface_tension, p.surface_tension);
  if (p.viscosity > 0)
    t.viscous_accel_rms = measure_term_effect(variant, Term::viscosity, p.viscosity);
}

// The two variants step in turn, so that both see the same load from other jobs.
std::pair<StageTiming, StageTiming> time_pair(const SceneDesc& shipped, const SceneDesc& all_on,
                                              int steps) {
  Timed a(shipped, "as shipped"), b(all_on, "all stages on");
  for (int i = 0; i < kWarmupSteps + steps; ++i) {
    a.step(i >= kWarmupSteps);
    b.step(i >= kWarmupSteps);
  }
  std::pair<StageTiming, StageTiming> out{a.finish(), b.finish()};
  measure_effects(out.first, shipped);
  measure_effects(out.second, all_on);
  return out;
}

}  // namespace

double measure_term_effect(const SceneDesc& scene, Term term, double value) {
  SceneDesc with = scene;
  with.name = scene.name + "_term_probe";
  with.blocks.clear();
  with.spheres.clear();
  const float radius = 0.25f * scene.box_size.minCoeff();
  with.spheres.push_back({Eigen::Vector3f::Zero(), radius, Eigen::Vector3f::Zero()});
  Parameters& p = with.params;
  p.gravity = 0;
  p.rotation_speed = 0;
  p.adaptive_time_step = 0;  // one sub-step, the same in both
  p.time_step = 1e-4;
  (term == Term::surface_tension ? p.surface_tension : p.viscosity) = value;
  SceneDesc without = with;
  (term == Term::surface_tension ? without.params.surface_tension : without.params.viscosity) = 0;
  constexpr float kShear = 0.1f;  // m/s
  Simulation on(with), off(without);
  for (Simulation* sim : {&on, &off}) {
    Particles& q = sim->particles_mutable();
    for (std::size_t i = 0; i < q.size(); ++i)
      q.velocity[i] = Eigen::Vector3f(
          kShear * std::sin(std::numbers::pi_v<float> * q.position[i].z() / radius), 0, 0);
    sim->step();
  }
  // Both seed and sort the same positions, so index i is one particle in both.
  const auto& a = on.particles().accel;
  const auto& b = off.particles().accel;
  if (a.size() != b.size()) throw std::logic_error("measure_term_effect: the two probes differ");
  double sum = 0;
  for (std::size_t i = 0; i < a.size(); ++i) sum += (a[i] - b[i]).cast<double>().squaredNorm();
  return a.empty() ? 0.0 : std::sqrt(sum / static_cast<double>(a.size()));
}

std::vector<StageTiming> measure_scene_stages(const std::string& scene_dir, bool quick,
                                              std::ostream& progress) {
  std::vector<std::filesystem::path> files;
  for (const auto& entry : std::filesystem::directory_iterator(scene_dir))
    if (entry.path().extension() == ".json") files.push_back(entry.path());
  std::sort(files.begin(), files.end());
  const int steps = quick ? 5 : 20;
  const Parameters defaults{};
  std::vector<StageTiming> out;
  for (const auto& file : files) {
    SceneDesc scene = load_scene_file(file.string());
    if (quick) scene.params.particle_count = std::min(scene.params.particle_count, 2000.0);
    progress << "  scene " << scene.name << " (" << file.filename().string() << ")\n" << std::flush;
    // Every optional stage on: a feature the scene leaves off gets the table's default (or, for
    // rotation whose default is 0, a slow 0.5 rad/s turn).
    SceneDesc all_on = scene;
    Parameters& p = all_on.params;
    if (p.surface_tension == 0) p.surface_tension = defaults.surface_tension;
    if (p.viscosity == 0) p.viscosity = defaults.viscosity;
    if (p.rotation_speed == 0) p.rotation_speed = 0.5;
    auto [shipped, on] = time_pair(scene, all_on, steps);
    out.push_back(shipped);
    out.push_back(on);
  }
  return out;
}

}  // namespace sph::report
