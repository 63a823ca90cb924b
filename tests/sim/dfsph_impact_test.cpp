// DFSPH where the fluid strikes a wall: the built-in dam break (a block released at one side of
// the 1 m cube) at 4000 particles meets the far wall at t = 0.25-0.3 s at 3.5-4 m/s. There the
// mirror images move with the fluid and the Jacobi iteration's couplings are strongest; with a
// fixed relaxation of 0.7 the iteration diverged (density 2.6 rho0; 112 of the 264 solves stopped
// at their cap), and the solver halves its relaxation when its error keeps growing
// (server/sim/dfsph_solver.cpp, kRelaxation). Measured with the guard: density at most 1.11 rho0,
// no solve at the cap over the 0.4 s (sph-run --particles 4000 --seconds 0.4 --set solver=dfsph).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "sph/parameters.h"
#include "sph/simulation.h"

namespace sph {
namespace {

TEST(DfsphImpact, DamBreakStrikingTheFarWallStaysNearRestDensity) {
  SceneDesc scene = default_scene();
  scene.params.particle_count = 4000;
  scene.params.solver = double(Solver::dfsph);
  Simulation sim(scene);
  double worst_density = 0, fastest = 0;
  int caps = 0, solves = 0;
  while (sim.time() < 0.4) {
    const StepStats& s = sim.step();
    worst_density = std::max(worst_density, s.density_error_max);
    fastest = std::max(fastest, s.max_speed);
    caps += s.iteration_cap_hits;
    solves += 2 * s.substeps;
  }
  // The front must have reached the far wall at speed, or the case tests nothing.
  EXPECT_GT(fastest, 3.0);
  EXPECT_LT(worst_density, 0.3);
  EXPECT_LT(caps, solves / 4) << caps << " of " << solves << " solves stopped at the cap";
}

}  // namespace
}  // namespace sph

namespace sph {
namespace {

// Switching the solver keeps the particles (the viewer's choice, tests/server), but DFSPH's warm
// starts must not carry a stiffness from before a stretch under Müller's solver into another flow.
TEST(DfsphSwitch, ASwitchOfSolverStartsTheSolvesFromZero) {
  SceneDesc scene = default_scene();
  scene.params.particle_count = 1000;
  scene.params.solver = double(Solver::dfsph);
  Simulation sim(scene);
  for (int k = 0; k < 5; ++k) sim.step();
  const auto& kappa = sim.particles().dfsph_density_kappa;
  auto nonzero = [&] {
    return std::count_if(kappa.begin(), kappa.end(), [](float v) { return v; });
  };
  ASSERT_GT(nonzero(), 0) << "the column carries no pressure: the case tests nothing";
  Parameters p = sim.parameters();
  p.solver = double(Solver::mueller2003);
  sim.set_parameters(p);
  EXPECT_EQ(nonzero(), 0);
  sim.step();
  p.solver = double(Solver::dfsph);
  sim.set_parameters(p);
  EXPECT_EQ(nonzero(), 0);
  // The same solver set again (another parameter changed) keeps the warm start.
  sim.step();
  const auto before = nonzero();
  ASSERT_GT(before, 0);
  p.viscosity = p.viscosity * 0.5;
  sim.set_parameters(p);
  EXPECT_EQ(nonzero(), before);
}

}  // namespace
}  // namespace sph

namespace sph {
namespace {

// A cap of one correction per solve: the column cannot reach the density tolerance in one, so
// its solves stop at the cap, each such stop is counted in the step's statistics, no solve runs
// past it, and the steps still end with finite values.
TEST(DfsphCap, SolvesStoppedAtTheCapAreCountedAndTheStepsGoOn) {
  SceneDesc scene = default_scene();
  scene.params.particle_count = 1000;
  scene.params.solver = double(Solver::dfsph);
  scene.params.dfsph_max_iterations = 1;
  Simulation sim(scene);
  long caps = 0, solves = 0;
  std::uint64_t guard_before = 0;
  while (sim.time() < 0.1) {
    const StepStats& s = sim.step();
    // Sub-steps tried: the accepted ones and those the guard rolled back (guard_events counts
    // since the start).
    const long tried = long(s.substeps) + long(s.guard_events - guard_before);
    guard_before = s.guard_events;
    EXPECT_LE(long(s.density_iterations), tried) << "a density solve ran past its cap of 1";
    EXPECT_LE(long(s.divergence_iterations), tried) << "a divergence solve ran past its cap";
    EXPECT_LE(long(s.iteration_cap_hits), 2 * tried);
    caps += s.iteration_cap_hits;
    solves += 2 * tried;
    ASSERT_TRUE(std::isfinite(s.max_speed));
  }
  EXPECT_GT(caps, solves / 4) << caps << " of " << solves << " solves stopped at the cap";
}

}  // namespace
}  // namespace sph
