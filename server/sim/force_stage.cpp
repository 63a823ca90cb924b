#include <algorithm>

#include "stages.h"

namespace sph {
namespace {

// One loop per particle over the gathered candidates. kViscosity is a template switch so that
// the mu = 0 variant carries no viscosity work at all, not even a multiply by zero.
template <bool kViscosity>
void force_loop(StageContext& ctx, bool with_surface_tension) {
  Particles& ps = ctx.particles;
  FluidFields& f = ctx.fields;
  // Pressure force density -sum_j m (p_i + p_j)/rho_j grad W(r_ij), i.e. the pair term
  // -m_i m_j (p_i + p_j)/(rho_i rho_j) grad W_ij: antisymmetric, so momentum is conserved.
  // Two departures from Muller et al. 2003 (docs/design.md, "Numerics", with the measurements):
  // - no 1/2 in (p_i + p_j)/2: their form tends to grad(p)/2 (the p_i part sums to
  //   p_i grad 1 = 0 inside the fluid); guarded by tests/sim (hydrostatic column);
  // - the gradient of the density's own kernel, not the spiky kernel's: then the pressure force
  //   is the gradient of the energy the density sum defines, and an inviscid fluid keeps its
  //   energy (tests/sim: Solver.InviscidColumnKeepsItsEnergy).
  // The kernel is the density's (kernels.h: DensityKernel): poly6 outside r* = h/sqrt(5), a
  // constant |grad W| inside, so particles closer than r* still push apart.
  const DensityKernel& w = ctx.kernels.density;
  const float pressure_scale = -ctx.mass * w.gradient_coef;
  const float viscosity_scale =
      float(ctx.params.viscosity) * ctx.mass * ctx.kernels.viscosity.laplacian_coef;
  const Eigen::Vector3f gravity(0, -float(ctx.params.gravity), 0);
  const FluidFields& g = ctx.ghosts.fields;
  for_each_cell(ctx.grid, ctx.buffers, [&](int c, CandidateBuffer& buf) {
    // Locals of the body, not captured references (see compute_density).
    const float h = ctx.kernels.viscosity.h, h2 = h * h;  // all kernels share h
    const float core2 = w.core2, core_peak = w.core_slope;
    const float tiny = 1e-12f * h2;  // keeps 1/r finite in lanes that are masked off
    using F = FluidFields;
    auto col = [&](std::vector<float> F::*member) { return column(f, g, member); };
    // The viscosity-free variant gathers only the five columns it reads; its velocity slots are
    // never touched.
    Gathered<8> cols{};
    if constexpr (kViscosity) {
      cols = buf.gather(ctx.grid, c, ctx.ghosts.cell_start,
                        std::array{col(&F::x), col(&F::y), col(&F::z), col(&F::inv_density),
                                   col(&F::pressure_density), col(&F::vx), col(&F::vy),
                                   col(&F::vz)});
    } else {
      const Gathered<5> five = buf.gather(ctx.grid, c, ctx.ghosts.cell_start,
                                          std::array{col(&F::x), col(&F::y), col(&F::z),
                                                     col(&F::inv_density),
                                                     col(&F::pressure_density)});
      std::copy(five.begin(), five.end(), cols.begin());
    }
    const auto [cx, cy, cz, c_inv_rho, c_p_rho, cvx, cvy, cvz] = cols;
    const std::size_t m = buf.size();
    for (std::uint32_t i = ctx.grid.cell_begin(c); i < ctx.grid.cell_end(c); ++i) {
      const float xi = f.x[i], yi = f.y[i], zi = f.z[i];
      const float pi = ps.pressure[i];
      float px = 0, py = 0, pz = 0;  // pressure sums
      float vx = 0, vy = 0, vz = 0;  // viscosity sums
      float close = 0;               // pairs inside r* (not the particle itself)
      if constexpr (kViscosity) {
        const float vxi = f.vx[i], vyi = f.vy[i], vzi = f.vz[i];
#pragma omp simd reduction(+ : px, py, pz, vx, vy, vz, close)
        for (std::size_t j = 0; j < m; ++j) {
          const float dx = xi - cx[j], dy = yi - cy[j], dz = zi - cz[j];
          const float r2 = dx * dx + dy * dy + dz * dz;
          const bool near = r2 < h2;
          const float q = h2 - r2;            // grad W_poly6 ~ (h^2 - r^2)^2 r_vec
          const float t = h - std::sqrt(r2);  // lap W_visc ~ (h - r)
          const float wp = near ? (pi * c_inv_rho[j] + c_p_rho[j]) * q * q : 0.0f;
          const float wv = near ? t * c_inv_rho[j] : 0.0f;
          close += (r2 < core2) & (r2 > 0.0f) ? 1.0f : 0.0f;
          px += wp * dx, py += wp * dy, pz += wp * dz;
          vx += wv * (cvx[j] - vxi), vy += wv * (cvy[j] - vyi), vz += wv * (cvz[j] - vzi);
        }
      } else {
#pragma omp simd reduction(+ : px, py, pz, close)
        for (std::size_t j = 0; j < m; ++j) {
          const float dx = xi - cx[j], dy = yi - cy[j], dz = zi - cz[j];
          const float r2 = dx * dx + dy * dy + dz * dz;
          const float q = h2 - r2;
          const float wp = r2 < h2 ? (pi * c_inv_rho[j] + c_p_rho[j]) * q * q : 0.0f;
          close += (r2 < core2) & (r2 > 0.0f) ? 1.0f : 0.0f;
          px += wp * dx, py += wp * dy, pz += wp * dz;
        }
      }
      if (close > 0.5f) {
        // The vector loop took poly6's gradient; inside r* the kernel's is core_peak r_vec / r.
        // A second pass only for particles with such a neighbour (docs/design.md, "Pair loops").
#pragma omp simd reduction(+ : px, py, pz)
        for (std::size_t j = 0; j < m; ++j) {
          const float dx = xi - cx[j], dy = yi - cy[j], dz = zi - cz[j];
          const float r2 = dx * dx + dy * dy + dz * dz;
          const float q = h2 - r2;
          const float extra = core_peak / std::sqrt(r2 + tiny) - q * q;
          const float wp =
              (r2 < core2) & (r2 > 0.0f) ? (pi * c_inv_rho[j] + c_p_rho[j]) * extra : 0.0f;
          px += wp * dx, py += wp * dy, pz += wp * dz;
        }
      }
      Eigen::Vector3f force_density = pressure_scale * Eigen::Vector3f(px, py, pz);
      if constexpr (kViscosity) force_density += viscosity_scale * Eigen::Vector3f(vx, vy, vz);
      Eigen::Vector3f a = f.inv_density[i] * force_density + gravity;
      if (with_surface_tension) a += ctx.surface_accel[i];
      ps.accel[i] = a;
    }
  });
}

}  // namespace

void compute_forces(StageContext& ctx, bool with_viscosity, bool with_surface_tension) {
  Particles& ps = ctx.particles;
  FluidFields& f = ctx.fields;
  if (with_viscosity) {
    const std::ptrdiff_t n = std::ptrdiff_t(ps.size());
#pragma omp parallel for schedule(static) if (n > 20000)
    for (std::ptrdiff_t i = 0; i < n; ++i) {
      f.vx[i] = ps.velocity[i].x();
      f.vy[i] = ps.velocity[i].y();
      f.vz[i] = ps.velocity[i].z();
    }
    force_loop<true>(ctx, with_surface_tension);
  } else {
    force_loop<false>(ctx, with_surface_tension);
  }
}

}  // namespace sph
