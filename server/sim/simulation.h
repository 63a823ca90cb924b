// The public face of the simulation library: build a scene, step it, read particles and
// statistics. No sockets, no protobuf: the server, tools and tests all drive this class.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <cstdint>
#include <memory>
#include <string_view>

#include "parameters.h"
#include "particles.h"
#include "scene.h"

namespace sph {

// The stages of one step, in pipeline order. A stage the scene does not need is not run, and its
// `ran` flag in StepStats stays false.
enum class Stage : int {
  neighbours = 0,  // sort by cell, build the grid
  density,         // poly6 sum, pressure from the equation of state
  colour_field,    // colour-field normal and curvature (surface tension only)
  forces,          // pressure (+ viscosity, + surface tension) accelerations
  viscosity,       // viscosity pass (mu = 0: skipped)
  integrate,       // symplectic Euler
  boundary,        // collision with the (moving) container walls
  count
};
constexpr int kStageCount = static_cast<int>(Stage::count);
std::string_view to_string(Stage stage);

struct StepStats {
  double wall_ms = 0;                          // whole step, all sub-steps
  std::array<double, kStageCount> stage_ms{};  // summed over sub-steps
  std::array<bool, kStageCount> stage_ran{};
  double dt = 0;                   // simulated time advanced by this step, s
  int substeps = 0;                // sub-steps taken
  double density_error_mean = 0;   // mean (rho - rho0)/rho0 over particles
  double density_error_max = 0;    // max  (rho - rho0)/rho0
  double max_speed = 0;            // m/s
  double kinetic_energy = 0;       // J
  int particles_outside = 0;       // particles outside the box after the step; must stay 0
  std::uint64_t guard_events = 0;  // cumulative rolled-back sub-steps since restart
};

class Simulation {
 public:
  // Throws std::invalid_argument with a message a user can act on when the scene is invalid.
  explicit Simulation(const SceneDesc& scene);

  // Applies every live parameter at once; values marked needs_restart are kept and applied by
  // restart(). Values must have passed check_parameter (throws std::invalid_argument otherwise).
  void set_parameters(const Parameters& params);
  const Parameters& parameters() const;  // as last set (pending restart values included)

  // Rebuilds the scene with the current parameters (particle count included).
  void restart();
  // Replaces the scene (and its parameters) and rebuilds.
  void load(const SceneDesc& scene);

  // Advances by one user time step (parameters().time_step), in sub-steps where the stability
  // limits require. Never leaves a non-finite value in the particle arrays.
  const StepStats& step();
  const StepStats& last_stats() const;

  double time() const;          // simulated time since restart, s
  std::uint64_t frame() const;  // steps since restart
  const Particles& particles() const;
  Particles& particles_mutable();  // for tests and validation set-ups (initial perturbations)
  const SceneDesc& scene() const;

  Eigen::Quaternionf orientation() const;  // of the box, world from box frame
  float support_radius() const;            // h, m
  float spacing() const;                   // initial lattice spacing d, m
  float particle_mass() const;             // kg

  ~Simulation();
  Simulation(Simulation&&) noexcept;
  Simulation& operator=(Simulation&&) noexcept;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace sph
