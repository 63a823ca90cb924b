// Rayleigh's l = 2 frequency, omega^2 = 8 sigma / (rho R^3), goes as sqrt(sigma): the droplet
// case at four times water's surface tension must still meet it, with both solvers. A frequency
// set by something else than the surface force (an acoustic mode of Müller's equation of state,
// a mode of DFSPH's solves) would stay where it was, half of the new theoretical one: an error
// of 0.5: with the run's sigma a quarter of the theory's (the frequency of water's drop against
// the theory at 4 sigma) this test measures 0.70 (Müller) and 0.38 (DFSPH). Measured at 461
// particles over two periods (the quick sweep's droplet): 0.064 and 0.033 at 4 sigma (0.018 at
// 0.291 N/m), 0.12 and 0.008 at water's; at 1021 particles over 2.5 periods 0.049 and 0.056 at
// 4 sigma, 0.031 and 0.015 at water's (README, "Surface tension").
#include <gtest/gtest.h>

#include <sstream>

#include "validation.h"

namespace sph::report {
namespace {

class DropletSigma : public ::testing::TestWithParam<double> {};

TEST_P(DropletSigma, TheFrequencyFollowsTheSurfaceTension) {
  DropletConfig config;
  config.particles = 500;  // 461 after the ball is cut from the lattice
  config.periods = 2.0;
  config.solver = GetParam();
  config.surface_tension = 4 * DropletConfig{}.surface_tension;
  std::ostringstream progress;
  const CaseResult r = run_droplet(config, progress);
  ASSERT_TRUE(r.ok) << r.note;
  std::printf("%s at sigma = %.4f N/m: frequency error %.4f\n", r.solver.c_str(),
              config.surface_tension, r.error);
  // The quick gates of water's droplet (tools/report/thresholds.cpp): 0.23 for Müller's
  // solver, 0.104 for DFSPH; both far below the 0.5 of a frequency that ignores sigma.
  EXPECT_LT(r.error, GetParam() == 0 ? 0.23 : 0.104);
}

INSTANTIATE_TEST_SUITE_P(Solvers, DropletSigma, ::testing::Values(0.0, 1.0),
                         [](const ::testing::TestParamInfo<double>& info) {
                           return std::string(info.param == 0 ? "mueller2003" : "dfsph");
                         });

}  // namespace
}  // namespace sph::report
