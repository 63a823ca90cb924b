// The dam break's first instants against potential flow: a column released at once.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <sstream>

#include "measures.h"
#include "validation.h"

namespace sph::report {
namespace {

// The horizontal acceleration, in units of g, of the front face of a rectangle a wide and 2a high
// at rest on a floor against a back wall, at height y, the instant it is released: the pressure
// solves Laplace's equation with p = 0 on the top and the front face, dp/dn = 0 on the back wall
// and dp/dy = -rho g on the floor; as the hydrostatic pressure minus a harmonic correction in
// cos(k y), k = (2n + 1) pi / (4a), a_x(y) = g sum_n tanh(k a) cos(k y) / (k a). It grows like
// log(a / y) towards the floor.
double front_face_acceleration(double y_over_a) {
  double sum = 0;
  for (int n = 0; n < 200000; ++n) {
    const double ka = (2 * n + 1) * std::numbers::pi / 4;
    sum += std::tanh(ka) * std::cos(ka * y_over_a) / ka;
  }
  return sum;
}

// The front (tools/report/dam_break.cpp: its lowest layer, at y = d/2) moves as
// Z - Z(0) = alpha T^2 / 4 with alpha = a_x(d/2) / g while the column is still a rectangle,
// T = t sqrt(2 g / a). Measured at 2000 particles (README, "Where the dam break's lead comes
// from"): DFSPH within 1% of it at T = 0.4, Müller's weakly compressible solver 7% behind (its
// pressure travels at c = 32 m/s); a pressure blast at the start (a column released compressed,
// or a solve that lets it fall into the floor and then springs back) puts the front ahead.
TEST(DamBreakStart, TheFrontMovesAsAColumnReleasedAtOnce) {
  for (const double solver : {1.0, 0.0}) {
    DamBreakConfig config;
    config.particles = 2000;
    config.solver = solver;
    config.end_T = 0.44;
    config.reference_csv = SPH_REPORT_DATA_DIR "/dambreak_front_martin_moyce_1952.csv";
    std::ostringstream progress;
    DamBreakSeries series;
    const CaseResult result = run_dam_break(config, progress, &series);
    ASSERT_FALSE(result.health.non_finite);
    const double d = result.measure("spacing");
    ASSERT_GT(d, 0);
    const double alpha = front_face_acceleration(0.5 * d / config.a);
    for (const double T : {0.2, 0.4}) {
      const double moved = interpolate(series.T, series.Z, T) - series.Z.front();
      const double theory = alpha * T * T / 4;
      EXPECT_NEAR(moved / theory, 1.0, 0.15)
          << result.solver << " at T = " << T << ": moved " << moved << ", potential flow "
          << theory << " (alpha " << alpha << ")";
    }
  }
}

// Released, the column reads as its own size: the front and the height are the outer particles'
// centres plus half their cell along the measure's axis. The fill puts the column's faces on cell
// faces, and at these counts its cells are not cubes of side d (the cube root of their volume):
// at 3900 particles d/2 in place of the half cell reads Z = 0.99944.
TEST(DamBreakStart, TheReleasedColumnReadsAsItsOwnSize) {
  for (const int particles : {3900, 8000}) {
    DamBreakConfig config;
    config.particles = particles;
    config.solver = 1;
    config.end_T = 0.02;
    config.reference_csv = SPH_REPORT_DATA_DIR "/dambreak_front_martin_moyce_1952.csv";
    std::ostringstream progress;
    DamBreakSeries series;
    run_dam_break(config, progress, &series);
    ASSERT_FALSE(series.Z.empty());
    EXPECT_NEAR(series.Z.front(), 1.0, 1e-5) << particles << " particles";
    EXPECT_NEAR(series.H.front(), 1.0, 1e-5) << particles << " particles";
  }
}

}  // namespace
}  // namespace sph::report
