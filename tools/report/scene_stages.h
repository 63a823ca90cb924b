// What a scene leaves out: which stages of the step pipeline ran for each shipped scene, and its
// time per step against the same scene with every optional stage switched on (surface tension,
// viscosity, moving walls). The surface mesh is built by the server only while a viewer
// subscribes to it; it is timed separately here with the library's mesher.
#pragma once

#include <array>
#include <iosfwd>
#include <string>
#include <vector>

#include "sph/simulation.h"

namespace sph::report {

struct StageTiming {
  std::string scene;    // scene name
  std::string variant;  // "as shipped" or "all stages on"
  int particles = 0;
  int steps = 0;  // timed user steps (after warm-up)
  double sigma = 0, mu = 0, rotation = 0;
  double ms_per_step = 0;
  double substeps_per_step = 0;
  double ms_per_substep = 0;
  std::array<bool, kStageCount> ran{};
  std::array<double, kStageCount> stage_ms_per_step{};
  std::array<double, kStageCount> stage_ms_total{};  // summed over the timed steps
  // What the optional terms do, by their effect (measure_term_effect): the RMS over the
  // particles of the acceleration the variant's surface tension and viscosity add on a probe
  // where each must act, m/s^2 (-1: the term is off in this variant).
  double surface_accel_rms = -1, viscous_accel_rms = -1;
  double mesh_ms = -1;  // one surface-mesh build on the final state, ms (-1: not measured)
};

// The acceleration one optional term adds, by its effect, on a state where the term must act: a
// ball of the scene's fluid (its parameters and particle count, radius a quarter of the box's
// smallest edge, at the centre: no wall within reach) without gravity, at rest but for a shear
// wave v_x = U sin(pi z / R), U = 0.1 m/s. It is stepped once (0.1 ms, one sub-step) with the
// term at `value` and once with the term at 0; the RMS over the particles of the difference of
// their accelerations is returned, m/s^2. Surface tension pulls the ball's curved surface in
// (sigma kappa over the surface layer), viscosity damps the wave (nu (pi/R)^2 U inside); the
// result is 0 when the code that computes the term did nothing.
enum class Term { surface_tension, viscosity };
double measure_term_effect(const SceneDesc& scene, Term term, double value);

// Loads each *.json in `scene_dir` (sorted by name) through the scene loader. quick: at most 2000
// particles and 5 timed steps; otherwise the scene's own count and 20 steps.
std::vector<StageTiming> measure_scene_stages(const std::string& scene_dir, bool quick,
                                              std::ostream& progress);

}  // namespace sph::report
