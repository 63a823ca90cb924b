// Quick versions of the stability suite against the real solver: every case that must hold is
// stable (no non-finite value, nobody outside, bounded compression), and the original program's
// fixed step breaks far above the CFL prediction (16 times) but not below it (half).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <iostream>

#include "stability.h"
#include "validation.h"

namespace sph::report {
namespace {

class QuickStability : public ::testing::TestWithParam<std::string> {};

TEST_P(QuickStability, Holds) {
  const StabilityResult r = run_stability_case(GetParam(), /*quick=*/true, std::cerr);
  const Health& h = r.health;
  EXPECT_FALSE(h.non_finite);
  EXPECT_EQ(h.max_outside, 0);
  EXPECT_EQ(h.max_outside_reported, 0);
  EXPECT_LT(h.late_density_error, r.density_bound);
  EXPECT_GT(h.sim_time, 0.0) << "no time was simulated";
  EXPECT_TRUE(r.stable()) << r.failure;
  // The run was not cut short (its CPU budget), and the steps advanced the time they were asked
  // for: the sub-step cap (64 per step) or the guard giving up would leave it behind.
  EXPECT_EQ(r.failure, "");
  EXPECT_GT(h.steps, 0);
  EXPECT_NEAR(h.sim_time, r.requested_time, 1e-3 * r.requested_time)
      << h.steps << " steps advanced " << h.sim_time << " s";
}

std::vector<std::string> must_hold() {
  std::vector<std::string> names;
  for (const auto& c : stability_cases(true))
    if (c.must_be_stable) names.push_back(c.name);
  return names;
}

INSTANTIATE_TEST_SUITE_P(Cases, QuickStability, ::testing::ValuesIn(must_hold()),
                         [](const auto& info) { return info.param; });

TEST(FixedStep, BreaksFarAboveTheCflStepAndHoldsBelowIt) {
  const int particles = 800, steps = 150;
  const double k = 1e5;
  const double cfl = 0.25 * probe_support_radius(particles) / std::sqrt(k);
  const auto below = run_fixed_step_probe({k, 0.5 * cfl, particles, steps});
  EXPECT_TRUE(probe_stable(below)) << "max compression " << below.health.max_density_error
                                   << ", guard events " << below.health.guard_events;
  // The dt study finds the break at about 9 times the CFL step here (c dt / h near 2: the
  // 0.25 h / c bound is conservative for this short run); 16 times is well past it.
  const auto above = run_fixed_step_probe({k, 16 * cfl, particles, steps});
  EXPECT_FALSE(probe_stable(above));
  // Whatever happened, nothing non-finite left the library.
  EXPECT_FALSE(above.health.non_finite);
}

TEST(StabilityCases, TheExtremeCasesRunWithDfsphToo) {
  // Issue 14's list: largest slider time step, viscosity 0 and maximum, surface tension maximum,
  // gravity x50, fastest rotation, one cell, outside the box, one particle, two coincident
  // particles, the memory limit's particle count (full sweep only).
  const std::vector<std::string> wanted{"time_step_max",
                                        "viscosity_zero",
                                        "viscosity_max",
                                        "surface_tension_max",
                                        "gravity_x50",
                                        "rotation_max",
                                        "one_cell",
                                        "outside_box",
                                        "single_particle",
                                        "two_at_one_position",
                                        "two_alone_at_one_position",
                                        "largest_count"};
  for (const bool quick : {false, true}) {
    const auto cases = stability_cases(quick);
    for (const auto& w : wanted) {
      const auto it = std::find_if(cases.begin(), cases.end(),
                                   [&](const StabilityCase& c) { return c.name == "dfsph_" + w; });
      if (quick && it == cases.end()) continue;  // full sweep only
      ASSERT_NE(it, cases.end()) << "dfsph_" << w;
      EXPECT_EQ(it->solver, Solver::dfsph);
      // What is not a promise yet is a study of the full sweep.
      EXPECT_TRUE(it->must_be_stable || it->full_only) << it->name;
      EXPECT_NE(it->settings.find("solver = dfsph"), std::string::npos) << it->settings;
      // The Müller case of the same name is still there, with Müller's solver.
      const auto m = std::find_if(cases.begin(), cases.end(),
                                  [&](const StabilityCase& c) { return c.name == w; });
      ASSERT_NE(m, cases.end()) << w;
      EXPECT_EQ(m->solver, Solver::mueller2003);
    }
  }
  // The stiffness is Müller's: no DFSPH variant of the stiff cases.
  EXPECT_THROW(run_stability_case("dfsph_stiff_x100_limits_on", true, std::cerr),
               std::invalid_argument);
}

TEST(StabilityCases, ADfsphCaseRunsDfsphAndCountsItsSolves) {
  // The one-particle case: a sub-step's two solves counted, none capped.
  const StabilityResult r = run_stability_case("dfsph_single_particle", true, std::cerr);
  EXPECT_EQ(r.solver, Solver::dfsph);
  EXPECT_GT(r.solves, 0);
  EXPECT_EQ(r.solves, 2 * (r.health.substeps + long(r.health.guard_events)));
  EXPECT_NEAR(r.wall_margin, 0.25 * r.spacing, 1e-6 * r.spacing);
  // Two particles alone at one position: the cubic spline's gradient vanishes at r = 0, so no
  // correction separates them; they must stay stable. (Their solves stopped at the cap while a
  // solve halved its relaxation only after two growths of its error; now they do not, so the
  // count of cap hits is not exercised by this case.)
  const StabilityResult pair =
      run_stability_case("dfsph_two_alone_at_one_position", true, std::cerr);
  EXPECT_LE(pair.cap_hits, pair.solves);
  EXPECT_TRUE(pair.stable());
  const StabilityResult m = run_stability_case("single_particle", true, std::cerr);
  EXPECT_EQ(m.solver, Solver::mueller2003);
  EXPECT_EQ(m.solves, 0);
  EXPECT_LT(m.wall_margin, 0.01 * m.spacing);
}

// DFSPH's sub-step moves a particle at most one CFL move, 0.4 d: a put-back within it (the
// particle went past the wall plane within one sub-step and came back before any sum saw it) is
// sound, one beyond it means a particle moved farther than the step allows.
TEST(StabilityCases, AParticlePutBackFartherThanOneCflMoveFailsADfsphCaseOnly) {
  StabilityResult r;
  r.density_bound = 1;
  r.spacing = 0.1;
  r.wall_margin = 0.025;
  r.solver = Solver::dfsph;
  EXPECT_NEAR(r.put_back_bound(), 0.04, 1e-12);
  r.health.max_wall_penetration = 0.025;  // put back by the margin: never beyond the wall
  EXPECT_FALSE(r.escaped_before_clamp());
  EXPECT_TRUE(r.stable());
  r.health.max_wall_penetration = 0.032;  // 0.07 d past the wall: within one CFL move
  EXPECT_FALSE(r.escaped_before_clamp());
  EXPECT_TRUE(r.stable());
  r.health.max_wall_penetration = 0.045;  // 0.45 d: farther than the step allows
  EXPECT_TRUE(r.escaped_before_clamp());
  EXPECT_FALSE(r.stable());
  r.solver = Solver::mueller2003;  // Müller's cases keep their meaning: listed, not gated
  EXPECT_NEAR(r.put_back_bound(), 0.025, 1e-12);
  EXPECT_TRUE(r.stable());
}

TEST(StabilityCases, KeyValuesCarryTheSolversFigures) {
  StabilityResult r;
  r.name = "dfsph_gravity_x50";
  r.solver = Solver::dfsph;
  r.spacing = 0.07;
  r.wall_margin = 0.0175;
  r.solves = 120;
  r.cap_hits = 7;
  r.max_solver_density_error = 2e-4;
  r.max_solver_divergence_error = 1e-3;
  r.health.max_wall_penetration = 0.01;
  const StabilityResult back = from_key_values(to_key_values(r));
  EXPECT_EQ(back.name, r.name);
  EXPECT_EQ(back.solver, Solver::dfsph);
  EXPECT_DOUBLE_EQ(back.spacing, r.spacing);
  EXPECT_DOUBLE_EQ(back.wall_margin, r.wall_margin);
  EXPECT_EQ(back.solves, 120);
  EXPECT_EQ(back.cap_hits, 7);
  EXPECT_DOUBLE_EQ(back.max_solver_density_error, 2e-4);
  EXPECT_DOUBLE_EQ(back.max_solver_divergence_error, 1e-3);
  EXPECT_DOUBLE_EQ(back.health.max_wall_penetration, 0.01);
}

TEST(StabilityCases, UnknownNameIsRefused) {
  EXPECT_THROW(run_stability_case("no_such_case", true, std::cerr), std::invalid_argument);
}

}  // namespace
}  // namespace sph::report

namespace sph::report {
namespace {

// The report's deep still column under DFSPH carries the hydrostatic pressure. DFSPH's pressure
// is what both of its solves applied (dfsph_solver.h): at the 4 ms step this column took before
// the deep-water step limit, the density solve's stiffness alone gave 0.76 of rho0 g (H - y)
// (RMS 13.8%), both 0.99 (1.3%). The limit now steps it at 2 ms, where the density solve's
// stiffness alone gives 0.983 (a scratch build, session 14), so this test no longer tells the two
// apart; it holds the column's pressure within 5%.
TEST(DfsphStillWater, TheReportsDeepColumnCarriesTheHydrostaticPressure) {
  StillWaterConfig config;
  config.particles = 4000;
  config.solver = 1;  // dfsph
  config.policy = DtPolicy::adaptive;
  const CaseResult r = run_still_water(config, std::cerr);
  ASSERT_TRUE(r.ok) << r.note;
  EXPECT_NEAR(r.measure("pressure_scale"), 1.0, 0.05);
  EXPECT_LT(r.error, 0.04) << "pressure RMS / (rho0 g H)";
}

}  // namespace
}  // namespace sph::report
