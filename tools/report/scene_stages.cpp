#include "scene_stages.h"

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <ostream>

#include "scene_loader.h"
#include "surface_mesh.h"

namespace sph::report {

namespace {

constexpr int kWarmupSteps = 2;  // first steps allocate buffers; not timed

StageTiming time_scene(const SceneDesc& scene, const std::string& variant, int steps) {
  Simulation sim(scene);
  StageTiming t;
  t.scene = scene.name;
  t.variant = variant;
  t.particles = static_cast<int>(sim.particles().size());
  t.steps = steps;
  t.sigma = scene.params.surface_tension;
  t.mu = scene.params.viscosity;
  t.rotation = scene.params.rotation_speed;
  for (int i = 0; i < kWarmupSteps; ++i) sim.step();
  long substeps = 0;
  double wall = 0;
  for (int i = 0; i < steps; ++i) {
    const StepStats& s = sim.step();
    wall += s.wall_ms;
    substeps += s.substeps;
    for (int k = 0; k < kStageCount; ++k) {
      t.ran[k] = t.ran[k] || s.stage_ran[k];
      t.stage_ms_per_step[k] += s.stage_ms[k] / steps;
    }
  }
  t.ms_per_step = wall / steps;
  t.substeps_per_step = static_cast<double>(substeps) / steps;
  t.ms_per_substep = substeps > 0 ? wall / substeps : 0;

  // The server's mesh stage, timed on the final state (second build: the first allocates).
  SurfaceMeshSettings settings;
  settings.support_radius = sim.support_radius();
  settings.spacing = sim.spacing();
  settings.grid_spacing = static_cast<float>(sim.parameters().mesh_spacing) * sim.support_radius();
  settings.box_size = scene.box_size;
  settings.orientation = sim.orientation();
  SurfaceMesher mesher;
  SurfaceMesh mesh;
  mesher.build(sim.particles().position_data(), sim.particles().size(), settings, mesh);
  const auto start = std::chrono::steady_clock::now();
  mesher.build(sim.particles().position_data(), sim.particles().size(), settings, mesh);
  t.mesh_ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  return t;
}

}  // namespace

std::vector<StageTiming> measure_scene_stages(const std::string& scene_dir, bool quick,
                                              std::ostream& progress) {
  std::vector<std::filesystem::path> files;
  for (const auto& entry : std::filesystem::directory_iterator(scene_dir))
    if (entry.path().extension() == ".json") files.push_back(entry.path());
  std::sort(files.begin(), files.end());
  const int steps = quick ? 8 : 30;
  const Parameters defaults{};
  std::vector<StageTiming> out;
  for (const auto& file : files) {
    SceneDesc scene = load_scene_file(file.string());
    if (quick) scene.params.particle_count = std::min(scene.params.particle_count, 4000.0);
    progress << "  scene " << scene.name << " (" << file.filename().string() << ")\n" << std::flush;
    out.push_back(time_scene(scene, "as shipped", steps));
    // Every optional stage on: a feature the scene leaves off gets the table's default (or, for
    // rotation whose default is 0, a slow 0.5 rad/s turn).
    SceneDesc all_on = scene;
    Parameters& p = all_on.params;
    if (p.surface_tension == 0) p.surface_tension = defaults.surface_tension;
    if (p.viscosity == 0) p.viscosity = defaults.viscosity;
    if (p.rotation_speed == 0) p.rotation_speed = 0.5;
    out.push_back(time_scene(all_on, "all stages on", steps));
  }
  return out;
}

}  // namespace sph::report
