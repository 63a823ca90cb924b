// The surface force against known answers: the Young-Laplace pressure of a drop at rest, and a
// drop that stays at rest (the force neither heats it nor tears its surface).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>

#include "sph/simulation.h"
#include "surface_calibration.h"

namespace sph {
namespace {

constexpr float kRadius = 0.01f;   // m
constexpr double kSigma = 0.0728;  // N/m

SceneDesc drop(double particles, double support_ratio) {
  SceneDesc s;
  s.name = "drop";
  s.box_size = Eigen::Vector3f::Constant(6 * kRadius);
  s.spheres.push_back({Eigen::Vector3f::Zero(), kRadius, Eigen::Vector3f::Zero()});
  s.params.particle_count = particles;
  s.params.gravity = 0;
  s.params.surface_tension = kSigma;
  s.params.stiffness = 10;
  s.params.viscosity = 0.1;  // relaxation of the lattice ball's staircase surface
  s.params.support_ratio = support_ratio;
  s.params.time_step = 0.005;
  return s;
}

double inner_pressure(const Simulation& sim) {
  const Particles& p = sim.particles();
  Eigen::Vector3f centre = Eigen::Vector3f::Zero();
  for (const auto& x : p.position) centre += x;
  centre /= float(p.size());
  double sum = 0;
  int n = 0;
  for (std::size_t i = 0; i < p.size(); ++i)
    if ((p.position[i] - centre).norm() < 0.5f * kRadius) sum += p.pressure[i], ++n;
  return n > 0 ? sum / n : 0;
}

double rms_speed(const Simulation& sim) {
  double v2 = 0;
  for (const auto& v : sim.particles().velocity) v2 += v.squaredNorm();
  return std::sqrt(v2 / double(sim.particles().size()));
}

TEST(SurfaceTension, RelaxedDropCarriesTheYoungLaplacePressure) {
  // p_inside = 2 sigma / R = 14.6 Pa. The force's weight is calibrated on a lattice ball of radius
  // 4 h at rest; this drop has R = 3.1 h (ratio 2) or 2.1 h (ratio 3) and is checked after
  // relaxing.
  for (double ratio : {2.0, 3.0}) {
    Simulation sim(drop(1000, ratio));
    while (sim.time() < 0.3) sim.step();
    const double laplace = 2 * kSigma / kRadius;
    const double measured = inner_pressure(sim) / laplace;
    std::printf("support ratio %.0f: inner pressure %.3f of 2 sigma/R, rms speed %.2g m/s\n", ratio,
                measured, rms_speed(sim));
    // README: 1.10-1.11 at both ratios. A sigma 20% off carries 0.88 or 1.32 of it.
    EXPECT_GT(measured, 1.0) << "support ratio " << ratio;
    EXPECT_LT(measured, 1.22) << "support ratio " << ratio;
  }
}

TEST(SurfaceTension, DropAtRestStaysAtRestAtLowViscosity) {
  // Müller et al.'s -sigma lap(c) n/|n| pushes the outermost particles outwards: this drop then
  // boils, at 0.41 m/s within a period. The continuum surface force keeps it near rest.
  Simulation sim(drop(1000, 3.0));
  while (sim.time() < 0.3) sim.step();
  Parameters p = sim.parameters();
  p.viscosity = 1e-3;  // water
  sim.set_parameters(p);
  const double period =
      2 * std::numbers::pi / std::sqrt(8 * kSigma / (1000 * kRadius * kRadius * kRadius));
  const double end = sim.time() + period;
  double worst = 0;
  while (sim.time() < end) {
    sim.step();
    worst = std::max(worst, rms_speed(sim));
  }
  std::printf("rms speed over one period at mu = 1e-3: at most %.3g m/s\n", worst);
  // Measured 0.0046 m/s (Müller's force: 0.41 m/s). For scale, the l = 2 mode at 10% deformation
  // moves the surface at about 0.012 m/s.
  EXPECT_LT(worst, 0.007);
}

TEST(SurfaceTension, CalibrationHoldsOverTheSupportRatiosAllowed) {
  // The outer layer's |n| h of a flat face, and a weight that makes up for the missing gas side.
  // Measured: 0.32, 1.00, 1.12, 1.17 and w = 1.89, 1.46, 1.62, 1.62 at ratios 1.2, 2, 3, 4.
  // (The relaxed-drop pressure holds at 2 and 3, tested above. At 1.2 a 1000-particle drop carries
  // 4.8 times 2 sigma/R, and at 4, where it is only 1.5 h in radius, 2.1 times.)
  for (double ratio : {1.2, 2.0, 3.0, 4.0}) {
    const SurfaceCalibration c = surface_calibration(ratio);
    std::printf("support ratio %.1f: outer layer |n| h = %.3f, weight %.3f\n", ratio,
                c.layer_length_h, c.weight);
    EXPECT_GT(c.layer_length_h, 0.2f) << ratio;
    EXPECT_LT(c.layer_length_h, 1.5f) << ratio;
    EXPECT_GT(c.weight, 1.0f) << ratio;
    EXPECT_LT(c.weight, 10.0f) << ratio;
    // The README's figures (a lattice computation: deterministic).
    if (ratio == 2.0) EXPECT_NEAR(c.weight, 1.46f, 0.02f);
    if (ratio == 3.0) EXPECT_NEAR(c.weight, 1.62f, 0.02f);
  }
}

}  // namespace
}  // namespace sph
