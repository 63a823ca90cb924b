// What one step reports: the stages it ran with their times, the time advanced and the fluid's
// state in a few numbers. The server puts these on the wire (proto/sph.proto: StepStats).
#pragma once

#include <array>
#include <cstdint>
#include <string_view>

namespace sph {

// The stages of one step, in pipeline order. A stage the scene does not need is not run, and its
// `ran` flag in StepStats stays false.
enum class Stage : int {
  neighbours = 0,  // sort by cell, build the grid
  density,         // poly6 sum, pressure from the equation of state
  colour_field,    // colour-field normal and curvature (surface tension only)
  forces,          // pressure, viscosity (one pair loop: mu = 0 takes a loop without it) and
                   // surface tension accelerations
  integrate,       // symplectic Euler
  boundary,        // collision with the (moving) container walls
  // DFSPH only (dfsph_solver.h); after the others so that the first six keep their numbers.
  divergence_solve,  // alpha factors and the divergence-free solve (after density)
  density_solve,     // constant-density solve (after forces), then the position update
  count
};
constexpr int kStageCount = static_cast<int>(Stage::count);
std::string_view to_string(Stage stage);

struct StepStats {
  double wall_ms = 0;                          // whole step, all sub-steps
  std::array<double, kStageCount> stage_ms{};  // summed over sub-steps
  std::array<bool, kStageCount> stage_ran{};
  double dt = 0;                  // simulated time advanced by this step, s
  int substeps = 0;               // sub-steps taken
  double density_error_mean = 0;  // mean (rho - rho0)/rho0 over particles
  double density_error_max = 0;   // max  (rho - rho0)/rho0
  double max_speed = 0;           // m/s
  double kinetic_energy = 0;      // J
  int particles_outside = 0;      // particles outside the box after the step; must stay 0
                                  // (the boundary stage clamps them, so it holds by design)
  // The farthest the boundary stage had to put a particle back inside, over the step's
  // sub-steps, m: how far the wall ghosts' pressure let a particle through a wall. Small against
  // the spacing in a sound run (tests/sim: Solver.DamBreak*).
  double wall_penetration_max = 0;
  // Solid bodies (bodies.h): fluid particles inside a body after the step (must stay 0: the
  // boundary stage projects them out), how many the projection had to put back over the step's
  // sub-steps, and how deep the deepest of them was, m (small against the spacing when the
  // boundary particles' pressure holds the fluid off: tests/sim/bodies_flow_test.cpp).
  int body_inside = 0;
  int body_corrections = 0;
  double body_penetration_max = 0;
  std::uint64_t guard_events = 0;  // cumulative rolled-back sub-steps since restart
  // The pressure solver (Parameters::solver) and, for DFSPH, what its solves did: corrections
  // summed over the sub-steps, the errors the last sub-step's solves reached (the density
  // solve's mean compression max(rho* - rho0, 0)/rho0, the divergence solve's mean
  // max(D rho/Dt, 0) dt/rho0) and how many solves stopped at dfsph_max_iterations.
  int solver = 0;
  int density_iterations = 0;
  int divergence_iterations = 0;
  double solver_density_error = 0;
  double solver_divergence_error = 0;
  int iteration_cap_hits = 0;
};

}  // namespace sph
