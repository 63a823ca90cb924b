#include "kernels.h"

#include <gtest/gtest.h>

#include <numbers>

namespace sph {
namespace {

// Sums over a lattice of spacing d around an interior point, each neighbour with volume d^3.
template <class F>
void for_lattice(float d, float h, F&& f) {
  const int reach = int(std::ceil(h / d)) + 1;
  for (int k = -reach; k <= reach; ++k)
    for (int j = -reach; j <= reach; ++j)
      for (int i = -reach; i <= reach; ++i) f(Eigen::Vector3f(float(i), float(j), float(k)) * d);
}

TEST(Kernels, Poly6SumsToOneOnALattice) {
  const float d = 0.01f, h = 2 * d;
  const Poly6Kernel w(h);
  double sum = 0;
  for_lattice(d, h, [&](const Eigen::Vector3f& r) { sum += w.value(r.squaredNorm()) * d * d * d; });
  EXPECT_NEAR(sum, 1.0, 0.02);  // about 1.01 at h = 2d (docs/design.md)
}

TEST(Kernels, GradientsSumToZeroAtAnInteriorPoint) {
  const float d = 0.01f, h = 2 * d;
  const Poly6Kernel w(h);
  const SpikyKernel s(h);
  // At the lattice point itself (the spiky r = 0 pair skipped), and for poly6 also off the
  // lattice, where the sum is not zero by symmetry alone.
  Eigen::Vector3d g6(0, 0, 0), gs(0, 0, 0), g6_off(0, 0, 0);
  double scale = 0;
  const Eigen::Vector3f off(0.3f * d, 0.1f * d, -0.2f * d);
  for_lattice(d, h, [&](const Eigen::Vector3f& p) {
    g6 += (w.gradient(-p) * d * d * d).cast<double>();
    gs += (s.gradient(-p) * d * d * d).cast<double>();
    g6_off += (w.gradient(off - p) * d * d * d).cast<double>();
    scale += (w.gradient(off - p) * d * d * d).norm();
  });
  ASSERT_GT(scale, 0);
  EXPECT_LT(g6.norm(), 1e-6 * scale);
  EXPECT_LT(gs.norm(), 1e-6 * scale);
  EXPECT_LT(g6_off.norm(), 0.05 * scale);
}

TEST(Kernels, ZeroOutsideSupport) {
  const float h = 0.1f;
  const Kernels k(h);
  EXPECT_EQ(k.poly6.value(h * h), 0.0f);
  EXPECT_EQ(k.poly6.value(1.5f * h * h), 0.0f);
  EXPECT_EQ(k.spiky.gradient(Eigen::Vector3f(h, 0, 0)).norm(), 0.0f);
  EXPECT_EQ(k.viscosity.laplacian(h), 0.0f);
  EXPECT_EQ(k.poly6.laplacian(h * h), 0.0f);
}

TEST(Kernels, LaplacianSignsAndValues) {
  const float h = 0.1f;
  const Kernels k(h);
  // lap W_visc = 45/(pi h^6)(h - r): positive inside, value at r = h/2.
  EXPECT_GT(k.viscosity.laplacian(0.5f * h), 0.0f);
  EXPECT_NEAR(k.viscosity.laplacian(0.5f * h), 45.0 / (std::numbers::pi * std::pow(h, 6)) * 0.5 * h,
              1e-3 * k.viscosity.laplacian(0.5f * h));
  // lap W_poly6 = -945/(32 pi h^9)(h^2 - r^2)(3h^2 - 7r^2): negative at the centre, positive
  // beyond r^2 = 3/7 h^2.
  EXPECT_LT(k.poly6.laplacian(0), 0.0f);
  EXPECT_GT(k.poly6.laplacian(0.8f * h * h), 0.0f);
  const double r2 = 0.25 * h * h;
  const double expect =
      -945.0 / (32 * std::numbers::pi * std::pow(h, 9)) * (h * h - r2) * (3 * h * h - 7 * r2);
  EXPECT_NEAR(k.poly6.laplacian(float(r2)), expect, 1e-4 * std::abs(expect));
}

// The cubic spline (DFSPH's kernel) integrates to one (a radial quadrature, exact to 1e-4) and
// its gradient is the derivative of its value, on both branches (q < 1/2 and q > 1/2).
TEST(Kernels, CubicSplineIntegratesToOneAndItsGradientIsItsSlope) {
  const float h = 0.1f;
  const CubicSplineKernel w(h);
  double integral = 0;
  const int steps = 20000;
  for (int k = 0; k < steps; ++k) {
    const double r = (k + 0.5) * h / steps;
    integral += 4 * std::numbers::pi * r * r * w.value(float(r * r)) * h / steps;
  }
  EXPECT_NEAR(integral, 1.0, 1e-4);
  EXPECT_EQ(w.value(h * h), 0.0f);
  EXPECT_NEAR(w.value(0), 8 / (std::numbers::pi * h * h * h), 1e-3 * w.value(0));
  const float e = 1e-4f;
  for (const Eigen::Vector3f r : {Eigen::Vector3f(0.02f, -0.01f, 0.015f),    // q = 0.27
                                  Eigen::Vector3f(0.05f, -0.04f, 0.03f)}) {  // q = 0.71
    for (int a = 0; a < 3; ++a) {
      Eigen::Vector3f dp = r, dm = r;
      dp[a] += e;
      dm[a] -= e;
      const double fd = (double(w.value(dp.squaredNorm())) - w.value(dm.squaredNorm())) / (2 * e);
      EXPECT_NEAR(w.gradient(r)[a], fd, 2e-3 * std::abs(fd) + 1e-1) << "q = " << r.norm() / h;
    }
  }
  EXPECT_EQ(w.gradient(Eigen::Vector3f::Zero()), Eigen::Vector3f::Zero());
}

TEST(Kernels, Poly6GradientMatchesFiniteDifferences) {
  const float h = 0.1f;
  const Poly6Kernel w(h);
  const Eigen::Vector3f r(0.03f, -0.02f, 0.04f);
  const float e = 1e-4f;
  for (int a = 0; a < 3; ++a) {
    Eigen::Vector3f dp = r, dm = r;
    dp[a] += e;
    dm[a] -= e;
    const double fd = (double(w.value(dp.squaredNorm())) - w.value(dm.squaredNorm())) / (2 * e);
    EXPECT_NEAR(w.gradient(r)[a], fd, 2e-3 * std::abs(fd) + 1e-2);
  }
  // The Laplacian against a second difference along each axis.
  double lap = 0;
  for (int a = 0; a < 3; ++a) {
    Eigen::Vector3d dp = r.cast<double>(), dm = r.cast<double>();
    dp[a] += 1e-3;
    dm[a] -= 1e-3;
    auto W = [&](const Eigen::Vector3d& x) {
      const double t = double(h) * h - x.squaredNorm();
      return t > 0 ? double(w.value_coef) * t * t * t : 0.0;
    };
    lap += (W(dp) - 2 * W(r.cast<double>()) + W(dm)) / 1e-6;
  }
  EXPECT_NEAR(w.laplacian(r.squaredNorm()), lap, 1e-2 * std::abs(lap));
}

TEST(Kernels, SpikyGradientMatchesFiniteDifferencesAndIsFiniteNearZero) {
  const float h = 0.1f;
  const SpikyKernel s(h);
  const double c = 15.0 / (std::numbers::pi * std::pow(double(h), 6));  // W_spiky = c (h - r)^3
  const Eigen::Vector3d r(0.03, 0.02, -0.01);
  for (int a = 0; a < 3; ++a) {
    Eigen::Vector3d dp = r, dm = r;
    dp[a] += 1e-6;
    dm[a] -= 1e-6;
    auto W = [&](const Eigen::Vector3d& x) { return c * std::pow(h - x.norm(), 3); };
    const double fd = (W(dp) - W(dm)) / 2e-6;
    EXPECT_NEAR(s.gradient(r.cast<float>())[a], fd, 1e-3 * std::abs(fd) + 1e-2);
  }
  // r -> 0: the magnitude tends to 45/(pi h^6) h^2, finite; r = 0 itself is skipped (zero).
  const float limit = 45.0f / (std::numbers::pi_v<float> * std::pow(h, 6)) * h * h;
  const Eigen::Vector3f tiny(1e-7f, 0, 0);
  EXPECT_TRUE(s.gradient(tiny).allFinite());
  EXPECT_NEAR(s.gradient(tiny).norm(), limit, 1e-3f * limit);
  EXPECT_EQ(s.gradient(Eigen::Vector3f::Zero()).norm(), 0.0f);
}

TEST(Kernels, DensityKernelIsPoly6OutsideTheCoreAndItsGradientIsItsSlope) {
  const float h = 0.02f;
  const Poly6Kernel p6(h);
  const DensityKernel w(h);
  EXPECT_NEAR(w.core, h / std::sqrt(5.0f), 1e-7f);
  // Poly6 outside r* (every neighbour of a lattice at h/2), larger inside (the cusp).
  for (float r : {0.5f * h, 0.7f * h, 0.99f * h})
    EXPECT_FLOAT_EQ(w.value(r * r), p6.value(r * r)) << r;
  EXPECT_GT(w.value(0), p6.value(0));
  // Continuous at r*, and the gradient is the slope of the value on both sides of it.
  const float below = w.core * (1 - 1e-4f), above = w.core * (1 + 1e-4f);
  EXPECT_NEAR(w.value(below * below), w.value(above * above), 1e-3f * w.value(w.core2));
  for (float r : {0.1f * h, 0.3f * h, 0.6f * h, 0.9f * h}) {
    const float e = 1e-3f * h;
    const float slope = (w.value((r + e) * (r + e)) - w.value((r - e) * (r - e))) / (2 * e);
    const Eigen::Vector3f g = w.gradient(Eigen::Vector3f(r, 0, 0));
    EXPECT_NEAR(g.x(), slope, 2e-3f * std::abs(slope)) << r;
    EXPECT_EQ(g.y(), 0.0f);
  }
  // Inside r* the gradient's magnitude is constant (close particles keep pushing apart); at r = 0
  // it is zero by symmetry, not NaN.
  EXPECT_NEAR(w.gradient(Eigen::Vector3f(0.05f * h, 0, 0)).norm(),
              w.gradient(Eigen::Vector3f(0.4f * h, 0, 0)).norm(),
              1e-4f * w.gradient(Eigen::Vector3f(0.4f * h, 0, 0)).norm());
  EXPECT_EQ(w.gradient(Eigen::Vector3f::Zero()).norm(), 0.0f);
}

}  // namespace
}  // namespace sph
