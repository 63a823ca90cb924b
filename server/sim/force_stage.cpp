#include "stages.h"

namespace sph {
namespace {

// One loop per particle over the gathered candidates. kViscosity is a template switch so that
// the mu = 0 variant carries no viscosity work at all, not even a multiply by zero.
template <bool kViscosity>
void force_loop(StageContext& ctx, bool with_surface_tension) {
  Particles& ps = ctx.particles;
  FluidFields& f = ctx.fields;
  const float h = ctx.kernels.spiky.h, h2 = ctx.kernels.spiky.h2;
  // Pressure force density -sum_j m (p_i + p_j)/rho_j grad W_ij, i.e. the pair term
  // -m_i m_j (p_i + p_j)/(rho_i rho_j) grad W_ij: antisymmetric, so momentum is conserved.
  // Muller et al. 2003 halve it, (p_i + p_j)/(2 rho_j), but the p_i part sums to
  // p_i sum_j V_j grad W ~ p_i grad 1 = 0 inside the fluid, so their form tends to grad p / 2 and a
  // column at rest then carries twice the hydrostatic pressure (measured 2.1-2.35 before this
  // change, tests/sim/solver_test.cpp). Without the 1/2 it tends to grad p.
  const float pressure_scale = -ctx.mass * ctx.kernels.spiky.gradient_coef;
  const float viscosity_scale =
      float(ctx.params.viscosity) * ctx.mass * ctx.kernels.viscosity.laplacian_coef;
  const Eigen::Vector3f gravity(0, -float(ctx.params.gravity), 0);
  const FluidFields& g = ctx.ghosts.fields;
  for_each_cell(ctx.grid, ctx.buffers, [&](int c, CandidateBuffer& buf) {
    if constexpr (kViscosity)
      buf.gather<8>(ctx.grid, c,
                    {f.x.data(), f.y.data(), f.z.data(), f.inv_density.data(),
                     f.pressure_density.data(), f.vx.data(), f.vy.data(), f.vz.data()},
                    ctx.ghosts.cell_start,
                    {g.x.data(), g.y.data(), g.z.data(), g.inv_density.data(),
                     g.pressure_density.data(), g.vx.data(), g.vy.data(), g.vz.data()});
    else
      buf.gather<5>(
          ctx.grid, c,
          {f.x.data(), f.y.data(), f.z.data(), f.inv_density.data(), f.pressure_density.data()},
          ctx.ghosts.cell_start,
          {g.x.data(), g.y.data(), g.z.data(), g.inv_density.data(), g.pressure_density.data()});
    const float* cx = buf.field(0);
    const float* cy = buf.field(1);
    const float* cz = buf.field(2);
    const float* c_inv_rho = buf.field(3);
    const float* c_p_rho = buf.field(4);
    const float* cvx = buf.field(5);
    const float* cvy = buf.field(6);
    const float* cvz = buf.field(7);
    const std::size_t m = buf.size();
    for (std::uint32_t i = ctx.grid.cell_begin(c); i < ctx.grid.cell_end(c); ++i) {
      const float xi = f.x[i], yi = f.y[i], zi = f.z[i];
      const float pi = ps.pressure[i];
      float px = 0, py = 0, pz = 0;  // pressure sums
      float vx = 0, vy = 0, vz = 0;  // viscosity sums
      if constexpr (kViscosity) {
        const float vxi = f.vx[i], vyi = f.vy[i], vzi = f.vz[i];
#pragma omp simd reduction(+ : px, py, pz, vx, vy, vz)
        for (std::size_t j = 0; j < m; ++j) {
          const float dx = xi - cx[j], dy = yi - cy[j], dz = zi - cz[j];
          const float r2 = dx * dx + dy * dy + dz * dz;
          const bool near = (r2 < h2) & (r2 > 0.0f);  // r = 0: spiky direction undefined
          const float r = std::sqrt(r2);
          const float t = h - r;
          const float wp = near ? (pi * c_inv_rho[j] + c_p_rho[j]) * t * t / r : 0.0f;
          const float wv = near ? t * c_inv_rho[j] : 0.0f;
          px += wp * dx, py += wp * dy, pz += wp * dz;
          vx += wv * (cvx[j] - vxi), vy += wv * (cvy[j] - vyi), vz += wv * (cvz[j] - vzi);
        }
      } else {
#pragma omp simd reduction(+ : px, py, pz)
        for (std::size_t j = 0; j < m; ++j) {
          const float dx = xi - cx[j], dy = yi - cy[j], dz = zi - cz[j];
          const float r2 = dx * dx + dy * dy + dz * dz;
          const bool near = (r2 < h2) & (r2 > 0.0f);
          const float r = std::sqrt(r2);
          const float t = h - r;
          const float wp = near ? (pi * c_inv_rho[j] + c_p_rho[j]) * t * t / r : 0.0f;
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
