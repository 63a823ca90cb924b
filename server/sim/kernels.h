// SPH smoothing kernels of Müller, Charypar & Gross 2003 (3D, zero for r >= h), as small values
// built from the support radius h. Each caches the powers of h it needs; there is no static state.
// Scalar helpers here serve set-up code and tests; the hot loops in the stages use the cached
// coefficients directly on gathered float arrays.
#pragma once

#include <Eigen/Core>
#include <cmath>
#include <numbers>

namespace sph {

// W_poly6(r) = 315/(64 pi h^9) (h^2 - r^2)^3: the colour field, and outside r* the density.
struct Poly6Kernel {
  float h = 0, h2 = 0;
  float value_coef = 0;      // 315/(64 pi h^9)
  float gradient_coef = 0;   // -945/(32 pi h^9)
  float laplacian_coef = 0;  // -945/(32 pi h^9)

  explicit Poly6Kernel(float support) : h(support), h2(support * support) {
    const double h9 = std::pow(double(support), 9);
    value_coef = float(315.0 / (64.0 * std::numbers::pi * h9));
    gradient_coef = float(-945.0 / (32.0 * std::numbers::pi * h9));
    laplacian_coef = gradient_coef;
  }
  // Takes r^2 so the density loop needs no square root.
  float value(float r2) const {
    if (r2 >= h2) return 0;
    const float t = h2 - r2;
    return value_coef * t * t * t;
  }
  // grad W = -945/(32 pi h^9) (h^2 - r^2)^2 r_vec; zero at r = 0 by symmetry.
  Eigen::Vector3f gradient(const Eigen::Vector3f& r) const {
    const float r2 = r.squaredNorm();
    if (r2 >= h2) return Eigen::Vector3f::Zero();
    const float t = h2 - r2;
    return gradient_coef * t * t * r;
  }
  // lap W = -945/(32 pi h^9) (h^2 - r^2)(3 h^2 - 7 r^2), the Laplacian of Müller et al. (2003)'s
  // colour-field surface force. The solver's surface force does not use it
  // (surface_tension_stage.cpp); the kernel tests do.
  float laplacian(float r2) const {
    if (r2 >= h2) return 0;
    return laplacian_coef * (h2 - r2) * (3 * h2 - 7 * r2);
  }
};

// The density kernel: W_poly6 outside r* = h/sqrt(5), where |grad W_poly6| peaks, and inside it
// the straight line that continues W_poly6 with that peak slope (a cusp at r = 0). Its gradient is
// the pressure force's kernel (force_stage.cpp): the same kernel for density and pressure keeps
// the fluid's energy, and the constant |grad| inside r* (the remedy of Thomas & Couchman 1992 for
// the cubic spline) keeps close particles apart, where grad W_poly6 would vanish at r = 0.
// Identical to W_poly6 for every neighbour of a lattice at spacing h/2 (r >= h/2 > r*); only the
// particle's own term changes, which the mass calibration absorbs.
struct DensityKernel {
  float h = 0, h2 = 0;
  float core2 = 0, core = 0;  // r*^2 = h^2/5, r*
  float tc = 0;               // h^2 - r*^2
  float value_coef = 0;       // 315/(64 pi h^9), as poly6
  float gradient_coef = 0;    // -945/(32 pi h^9), as poly6
  float core_slope = 0;       // (h^2 - r*^2)^2 r*: |grad W| / |gradient_coef| inside r*

  explicit DensityKernel(float support) : h(support), h2(support * support) {
    const Poly6Kernel poly6(support);
    value_coef = poly6.value_coef;
    gradient_coef = poly6.gradient_coef;
    core2 = h2 / 5;
    core = std::sqrt(core2);
    tc = h2 - core2;
    core_slope = tc * tc * core;
  }
  // The straight line inside r*, from r (branch-free, for the density loop's second pass).
  float cusp(float r) const { return tc * tc * tc + 6 * core_slope * (core - r); }
  // The sum's term without value_coef, from r^2 (r only needed inside r*).
  float shape(float r2) const {
    if (r2 >= h2) return 0;
    if (r2 >= core2) {
      const float t = h2 - r2;
      return t * t * t;
    }
    return cusp(std::sqrt(r2));
  }
  float value(float r2) const { return value_coef * shape(r2); }
  // grad W: gradient_coef (h^2 - r^2)^2 r_vec outside r*, gradient_coef core_slope r_vec/r inside.
  Eigen::Vector3f gradient(const Eigen::Vector3f& r) const {
    const float r2 = r.squaredNorm();
    if (r2 >= h2 || r2 == 0) return Eigen::Vector3f::Zero();
    const float t = h2 - r2;
    const float s = r2 >= core2 ? t * t : core_slope / std::sqrt(r2);
    return gradient_coef * s * r;
  }
};

// grad W_spiky(r) = -45/(pi h^6) (h - r)^2 r_vec/r, Müller et al. (2003)'s pressure kernel. The
// solver does not use it (it is not the gradient of the density kernel; docs/design.md,
// "Numerics", and force_stage.cpp); the kernel tests and comparisons do. Its direction is undefined
// at r = 0, so that pair contributes nothing (two coincident particles push each other nowhere).
struct SpikyKernel {
  float h = 0, h2 = 0;
  float gradient_coef = 0;  // -45/(pi h^6)

  explicit SpikyKernel(float support) : h(support), h2(support * support) {
    gradient_coef = float(-45.0 / (std::numbers::pi * std::pow(double(support), 6)));
  }
  Eigen::Vector3f gradient(const Eigen::Vector3f& r) const {
    const float r2 = r.squaredNorm();
    if (r2 >= h2 || r2 <= 0) return Eigen::Vector3f::Zero();
    const float len = std::sqrt(r2);
    const float t = h - len;
    return (gradient_coef * t * t / len) * r;
  }
};

// lap W_visc(r) = 45/(pi h^6) (h - r), used for viscosity. (Only the Laplacian of Müller's
// viscosity kernel is ever needed; it is positive, so viscosity always smooths velocities.)
struct ViscosityKernel {
  float h = 0;
  float laplacian_coef = 0;  // 45/(pi h^6)

  explicit ViscosityKernel(float support) : h(support) {
    laplacian_coef = float(45.0 / (std::numbers::pi * std::pow(double(support), 6)));
  }
  float laplacian(float r) const { return r >= h ? 0.0f : laplacian_coef * (h - r); }
};

// The cubic B-spline of Monaghan & Lattanzio 1985 in the normalisation with support h (q = r/h):
// W = 8/(pi h^3) (6 q^3 - 6 q^2 + 1) for q <= 1/2, 16/(pi h^3) (1 - q)^3 for q <= 1. The DFSPH
// solver's kernel for density and pressure (dfsph_solver.h), as in Bender & Koschier 2017: its
// gradient, unlike poly6's, peaks at r = h/3 (2/3 of the spacing at h = 2 d), which keeps the
// Jacobi iteration of the solves convergent without relaxation.
struct CubicSplineKernel {
  float h = 0, h2 = 0, inv_h = 0;
  float value_coef = 0;     // 8/(pi h^3)
  float gradient_coef = 0;  // 48/(pi h^4)

  explicit CubicSplineKernel(float support)
      : h(support), h2(support * support), inv_h(1.0f / support) {
    value_coef = float(8.0 / (std::numbers::pi * std::pow(double(support), 3)));
    gradient_coef = float(48.0 / (std::numbers::pi * std::pow(double(support), 4)));
  }
  // W / value_coef, from r^2.
  float shape(float r2) const {
    if (r2 >= h2) return 0;
    const float q = std::sqrt(r2) * inv_h;
    if (q <= 0.5f) return 6 * q * q * (q - 1) + 1;
    const float t = 1 - q;
    return 2 * t * t * t;
  }
  float value(float r2) const { return value_coef * shape(r2); }
  // grad W = gradient_coef slope(r^2) r_vec with slope = (3q - 2)/h for q <= 1/2 (finite at
  // r = 0, where the gradient vanishes with r_vec) and -(1 - q)^2 / r beyond; 0 outside.
  float slope(float r2) const {
    if (r2 >= h2) return 0;
    const float r = std::sqrt(r2), q = r * inv_h;
    if (q <= 0.5f) return (3 * q - 2) * inv_h;
    const float t = 1 - q;
    return -t * t / r;
  }
  Eigen::Vector3f gradient(const Eigen::Vector3f& r) const {
    return gradient_coef * slope(r.squaredNorm()) * r;
  }
};

struct Kernels {
  Poly6Kernel poly6;      // colour field
  DensityKernel density;  // density and pressure
  SpikyKernel spiky;
  ViscosityKernel viscosity;
  CubicSplineKernel cubic;  // DFSPH's density and pressure
  explicit Kernels(float support)
      : poly6(support), density(support), spiky(support), viscosity(support), cubic(support) {}
};

}  // namespace sph
