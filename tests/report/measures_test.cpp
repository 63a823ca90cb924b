// The report's error measures on synthetic data with known answers.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <random>

#include "measures.h"
#include "validation.h"

namespace sph::report {
namespace {

// A lattice column of spacing d, width w, height H on the floor y = 0, with hydrostatic pressure
// and density scaled by `pressure_factor`.
struct Column {
  std::vector<Eigen::Vector3f> position;
  std::vector<float> pressure, density;
};
Column make_column(double d, double w, double H, double rho0, double g, double k,
                   double pressure_factor) {
  Column c;
  for (double y = 0.5 * d; y < H; y += d)
    for (double x = 0.5 * d; x < w; x += d)
      for (double z = 0.5 * d; z < w; z += d) {
        c.position.emplace_back(x, y, z);
        const double p = pressure_factor * rho0 * g * (H - y);
        c.pressure.push_back(static_cast<float>(p));
        c.density.push_back(static_cast<float>(rho0 + p / k));
      }
  return c;
}

HydrostaticSetup setup_for(double H) {
  HydrostaticSetup s;
  s.floor_y = 0;
  s.height = H;
  s.rest_density = 1000;
  s.gravity = 9.81;
  s.stiffness = 1000;
  s.support = 0.02;
  s.bins = 10;
  return s;
}

TEST(HydrostaticProfile, ExactColumnHasNoErrorAndTheRightCompression) {
  const Column c = make_column(0.005, 0.05, 0.2, 1000, 9.81, 1000, 1.0);
  HydrostaticProfile profile(setup_for(0.2));
  profile.add(c.position, c.pressure, c.density);
  const auto r = profile.result();
  EXPECT_LT(r.pressure_rms, 1e-4);
  EXPECT_LT(r.pressure_rms_interior, 1e-4);
  EXPECT_NEAR(r.bottom_compression_expected, 9.81 * 0.2 / 1000, 1e-12);
  EXPECT_NEAR(r.bottom_compression, r.bottom_compression_expected, 1e-5);
}

TEST(HydrostaticProfile, TenPercentTooMuchPressureIsSeen) {
  const Column c = make_column(0.005, 0.05, 0.2, 1000, 9.81, 1000, 1.1);
  HydrostaticProfile profile(setup_for(0.2));
  profile.add(c.position, c.pressure, c.density);
  const auto r = profile.result();
  // RMS of 0.1 (H - y)/H over the depth: 0.1 / sqrt(3).
  EXPECT_NEAR(r.pressure_rms, 0.1 / std::sqrt(3.0), 3e-3);
  EXPECT_NEAR(r.bottom_compression / r.bottom_compression_expected, 1.1, 1e-3);
  // A constant factor: the shape is still hydrostatic.
  EXPECT_NEAR(r.pressure_scale, 1.1, 1e-3);
  EXPECT_LT(r.pressure_shape_rms, 1e-3);
  EXPECT_EQ(r.empty_bins, 0);
}

TEST(HydrostaticProfile, NonHydrostaticShapeIsSeen) {
  // Uniform pressure at half the bottom value: right on average, wrong in shape.
  Column c = make_column(0.005, 0.05, 0.2, 1000, 9.81, 1000, 1.0);
  for (auto& p : c.pressure) p = static_cast<float>(0.5 * 1000 * 9.81 * 0.2);
  HydrostaticProfile profile(setup_for(0.2));
  profile.add(c.position, c.pressure, c.density);
  EXPECT_GT(profile.result().pressure_shape_rms, 0.1);
}

TEST(HydrostaticProfile, ColumnFarBelowItsHeightIsAnError) {
  Column c = make_column(0.005, 0.05, 0.04, 1000, 9.81, 1000, 1.0);  // a fifth of the height
  HydrostaticProfile profile(setup_for(0.2));
  profile.add(c.position, c.pressure, c.density);
  EXPECT_THROW(profile.result(), std::runtime_error);
}

TEST(FrontPosition, IgnoresLoneSprayButFollowsTheBulk) {
  std::vector<Eigen::Vector3f> p;
  const double d = 0.01;
  for (int i = 0; i < 20; ++i)
    for (int j = 0; j < 5; ++j) p.emplace_back(-1 + (i + 0.5) * d, -0.5 + (j + 0.5) * d, 0);
  const double bulk = 20 * d - 0.5 * d;  // last column centre, from the back wall at x = -1
  EXPECT_NEAR(front_position(p, -1, -0.5, 2 * d, 2 * d), bulk, 1e-6);
  p.emplace_back(-1 + 0.5, -0.5 + 0.005, 0);  // one spray particle far ahead near the floor
  p.emplace_back(-1 + 0.6, -0.5 + 0.005, 0);  // and another
  EXPECT_NEAR(front_position(p, -1, -0.5, 2 * d, 2 * d), bulk, 1e-6);
  p.emplace_back(-1 + 0.9, -0.5 + 0.5, 0);  // far above the floor: not in the band at all
  EXPECT_NEAR(front_position(p, -1, -0.5, 2 * d, 2 * d), bulk, 1e-6);
  EXPECT_NEAR(height_at_wall(p, -1, -0.5, 2 * d, 2 * d), 4.5 * d, 1e-6);
  EXPECT_EQ(front_position({}, 0, 0, 1, 1), 0.0);
}

TEST(ReferenceComparison, RmsOfAConstantOffset) {
  const std::vector<double> ref_t{1, 2, 3}, ref_z{1, 2, 3};
  const std::vector<double> run_t{0, 0.5, 1.5, 2.5, 3.5}, run_z{0.1, 0.6, 1.6, 2.6, 3.6};
  EXPECT_NEAR(rms_against_reference(run_t, run_z, ref_t, ref_z), 0.1, 1e-12);
  const std::vector<double> short_t{0, 2}, short_z{0, 2};
  EXPECT_THROW(rms_against_reference(short_t, short_z, ref_t, ref_z), std::runtime_error);
  EXPECT_NEAR(interpolate(run_t, run_z, 1.0), 1.1, 1e-12);
}

// A run that is the data moved earlier by a known dT (the front leading it) gives that dT back
// with no RMS left, while its raw RMS is large; moved later, the shift comes back negative.
TEST(ReferenceComparison, BestTimeShiftGivesBackAKnownShift) {
  const Reference ref =
      read_reference_csv(SPH_REPORT_DATA_DIR "/dambreak_front_martin_moyce_1952.csv");
  // A smooth front through the data: Z(T) = 1 + 0.25 T^2 / (1 + 0.1 T) (close to the data's shape).
  auto front = [](double T) { return T <= 0 ? 1.0 : 1 + 0.25 * T * T / (1 + 0.1 * T); };
  for (double shift : {0.23, -0.17, 0.0}) {
    std::vector<double> run_t, run_z, ref_z;
    for (int k = 0; k <= 400; ++k) {
      run_t.push_back(0.02 * k);
      run_z.push_back(front(0.02 * k + shift));
    }
    for (double T : ref.t) ref_z.push_back(front(T));
    const TimeShiftFit fit = best_time_shift(run_t, run_z, ref.t, ref_z);
    EXPECT_NEAR(fit.shift, shift, 2e-3) << shift;
    EXPECT_LT(fit.rms, 2e-3) << shift;
    if (shift != 0) {
      EXPECT_GT(rms_against_reference(run_t, run_z, ref.t, ref_z), 0.05) << shift;
    }
  }
  // A run that does not reach the data's end shifted by the largest shift searched.
  const std::vector<double> short_t{0, 1, 2, 3.5}, short_z{1, 1.2, 2, 3.8};
  EXPECT_THROW(best_time_shift(short_t, short_z, ref.t, ref.z, 1.0), std::runtime_error);
}

TEST(ReferenceComparison, FittedSlopeUsesOnlyTheRange) {
  // Slope 1.5 on [1, 3]; outside it the curve bends away (slope 0 before, 4 after).
  std::vector<double> t, y;
  for (int k = 0; k <= 50; ++k) {
    const double T = 0.1 * k;
    t.push_back(T);
    y.push_back(T < 1 ? 2.5 : T <= 3 ? 1 + 1.5 * T : 5.5 + 4 * (T - 3));
  }
  EXPECT_NEAR(fitted_slope(t, y, 1.0, 3.0), 1.5, 1e-9);
  EXPECT_GT(fitted_slope(t, y, 0.0, 5.0), 1.6);
  EXPECT_THROW(fitted_slope(t, y, 1.01, 1.09), std::runtime_error);
}

TEST(ReferenceComparison, ReadsTheShippedMartinMoyceData) {
  const Reference ref =
      read_reference_csv(SPH_REPORT_DATA_DIR "/dambreak_front_martin_moyce_1952.csv");
  ASSERT_EQ(ref.t.size(), 15u);
  EXPECT_DOUBLE_EQ(ref.t.front(), 0.41);
  EXPECT_DOUBLE_EQ(ref.z.front(), 1.11);
  EXPECT_DOUBLE_EQ(ref.t.back(), 3.33);
  EXPECT_DOUBLE_EQ(ref.z.back(), 4.11);
}

TEST(ReferenceComparison, BadFileNamesTheLine) {
  const auto path = std::filesystem::temp_directory_path() / "sph_report_bad_reference.csv";
  {
    std::ofstream out(path);
    out << "# comment\nT,Z\n0.1,1\n0.2;x\n";
  }
  try {
    read_reference_csv(path.string());
    FAIL() << "a malformed line was accepted";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(":4:"), std::string::npos) << e.what();
  }
  std::filesystem::remove(path);
  EXPECT_THROW(read_reference_csv("/nonexistent/reference.csv"), std::runtime_error);
}

TEST(OscillationFit, FindsTheFrequencyOfADampedNoisySinusoidWithDrift) {
  std::mt19937 rng(7);
  std::normal_distribution<double> noise(0, 0.002);
  const double omega = 24.0;
  std::vector<double> t, s;
  for (int i = 0; i < 400; ++i) {
    const double ti = i * 0.002;
    t.push_back(ti);
    s.push_back(0.01 + 0.003 * ti + 0.05 * std::exp(-0.2 * ti) * std::sin(omega * ti) + noise(rng));
  }
  const auto fit = fit_oscillation(t, s, 0.3 * omega, 4 * omega);
  EXPECT_NEAR(fit.omega, omega, 0.01 * omega);
  EXPECT_GT(fit.r_squared, 0.9);
  EXPECT_NEAR(fit.amplitude, 0.05, 0.01);
}

TEST(OscillationFit, PureNoiseFitsPoorly) {
  std::mt19937 rng(3);
  std::normal_distribution<double> noise(0, 1);
  std::vector<double> t, s;
  for (int i = 0; i < 400; ++i) t.push_back(i * 0.002), s.push_back(noise(rng));
  EXPECT_LT(fit_oscillation(t, s, 5, 100).r_squared, 0.2);
}

TEST(Quadrupole, ZeroForALatticeBallPositiveWhenStretchedAlongZ) {
  std::vector<Eigen::Vector3f> ball, stretched;
  for (int i = -6; i <= 6; ++i)
    for (int j = -6; j <= 6; ++j)
      for (int k = -6; k <= 6; ++k)
        if (i * i + j * j + k * k <= 36) {
          ball.emplace_back(i, j, k);
          stretched.emplace_back(0.95f * i, 0.95f * j, 1.1f * k);
        }
  EXPECT_NEAR(quadrupole_deformation(ball), 0.0, 1e-9);
  EXPECT_GT(quadrupole_deformation(stretched), 0.1);
}

TEST(Droplet, RayleighFrequency) {
  // omega^2 = 8 sigma / (rho R^3) for sigma = 0.0728, rho = 1000, R = 0.01: 582.4 rad^2/s^2.
  EXPECT_NEAR(droplet_omega(0.0728, 1000, 0.01), std::sqrt(582.4), 1e-6);
}

// The still level from the water's mass: M / rho0 spread over the tank's floor, plus the volume a
// body puts under it. A tank 0.4 x 0.5 x 0.4 m (floor y = -0.25; float sizes, so 1e-7 m): 36 kg of
// water of 900 kg/m^3 (0.04 m^3) stands 0.25 m deep; an upright box 0.2 x 0.1 x 0.2 m with its
// bottom at y = -0.05 displaces 0.04 (L + 0.05), so L solves 0.16 (L + 0.25) = 0.04 + 0.04 (L +
// 0.05): L = 1/60 m. Fully under (bottom at -0.2), it adds its whole 0.004 m^3: L = 0.025. The
// particle count and spacing play no part (floating_box.cpp: a particle holds m / rho0, not d^3).
TEST(MassLevel, WaterMassOverRestDensityPlusTheBodysSubmergedPart) {
  const Eigen::Vector3f tank(0.4f, 0.5f, 0.4f);
  const auto none = [](double) { return 0.0; };
  EXPECT_NEAR(mass_level(36, 900, tank, 0, none), 0.0, 1e-7);
  const auto box = [](double s) { return 0.04 * std::min(s, 0.1); };
  EXPECT_NEAR(mass_level(36, 900, tank, -0.05, box), 1.0 / 60, 1e-7);
  EXPECT_NEAR(mass_level(36, 900, tank, -0.2, box), 0.025, 1e-7);
  // Twice the rest density, half the volume: 0.125 m deep without the body.
  EXPECT_NEAR(mass_level(36, 1800, tank, 0, none), -0.125, 1e-7);
}

// The wall pressure's line: particles in the columns near the walls with p = 1.06 rho0 g (0.01 - y)
// give that slope and zero; those in the middle (here at ten times the pressure) and those within
// 2 d of the floor or above `top` are left out.
TEST(WallPressureFit, FindsTheSlopeAndZeroOfTheWallColumnsOnly) {
  const Eigen::Vector3f tank(0.4f, 0.5f, 0.4f);
  const float d = 0.02f;
  const double slope = 1.06 * 1000 * 9.81, zero = 0.01;
  std::vector<Eigen::Vector3f> x;
  std::vector<float> p;
  for (int i = 0; i < 20; ++i)
    for (int k = 0; k < 20; ++k)
      for (int j = 0; j < 12; ++j) {
        const float px = -0.19f + 0.02f * float(i), pz = -0.19f + 0.02f * float(k);
        const float py = -0.24f + 0.02f * float(j);
        const bool wall = std::max(std::abs(px), std::abs(pz)) >= 0.12f;
        const bool kept = py > -0.25f + 2 * d && py < -0.03f;
        x.emplace_back(px, py, pz);
        p.push_back(float(slope * (zero - py) * (wall ? 1.0 : 10.0) + (kept ? 0.0 : 5000.0)));
      }
  const HydrostaticFit fit = wall_pressure_fit(x, p, tank, d, 0.12f, -0.03);
  EXPECT_EQ(fit.points, long(400 - 144) * 9);  // 256 wall columns, 9 heights in (-0.21, -0.03)
  EXPECT_NEAR(fit.slope / slope, 1, 1e-4);
  EXPECT_NEAR(fit.zero, zero, 1e-5);
  // A single height: no line.
  const HydrostaticFit flat =
      wall_pressure_fit(std::span(x).first(1), std::span(p).first(1), tank, d, 0.12f, 0);
  EXPECT_EQ(flat.slope, 0);
}

}  // namespace
}  // namespace sph::report
