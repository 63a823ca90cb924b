// Quick versions of the stability suite against the real solver: every case that must hold is
// stable (no non-finite value, nobody outside, bounded compression), and the original program's fixed step
// breaks far above the CFL prediction (16 times) but not below it (half).
#include <gtest/gtest.h>

#include <cmath>
#include <iostream>

#include "stability.h"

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

TEST(StabilityCases, UnknownNameIsRefused) {
  EXPECT_THROW(run_stability_case("no_such_case", true, std::cerr), std::invalid_argument);
}

}  // namespace
}  // namespace sph::report
