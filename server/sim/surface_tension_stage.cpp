#include "stages.h"

namespace sph {

void compute_surface_tension(StageContext& ctx) {
  Particles& ps = ctx.particles;
  FluidFields& f = ctx.fields;
  const FluidFields& g = ctx.ghosts.fields;
  ctx.surface_accel.resize(ps.size());
  const float h2 = ctx.kernels.poly6.h2;
  const float grad_scale = ctx.mass * ctx.kernels.poly6.gradient_coef;
  const float lap_scale = ctx.mass * ctx.kernels.poly6.laplacian_coef;
  const float sigma = float(ctx.params.surface_tension);
  const float threshold = float(ctx.params.surface_threshold);
  for_each_cell(ctx.grid, ctx.buffers, [&](int c, CandidateBuffer& buf) {
    // The ghosts make the walls wet: the colour field runs on through them, so no surface force
    // pulls the fluid off a wall.
    buf.gather<4>(ctx.grid, c, {f.x.data(), f.y.data(), f.z.data(), f.inv_density.data()},
                  ctx.ghosts.cell_start,
                  {g.x.data(), g.y.data(), g.z.data(), g.inv_density.data()});
    const float* cx = buf.field(0);
    const float* cy = buf.field(1);
    const float* cz = buf.field(2);
    const float* c_inv_rho = buf.field(3);
    const std::size_t m = buf.size();
    for (std::uint32_t i = ctx.grid.cell_begin(c); i < ctx.grid.cell_end(c); ++i) {
      const float xi = f.x[i], yi = f.y[i], zi = f.z[i];
      float nx = 0, ny = 0, nz = 0, lap = 0;
      // The self pair is kept: grad W(0) = 0, and lap W(0) belongs to the colour field's
      // Laplacian as in the sum over all j.
#pragma omp simd reduction(+ : nx, ny, nz, lap)
      for (std::size_t j = 0; j < m; ++j) {
        const float dx = xi - cx[j], dy = yi - cy[j], dz = zi - cz[j];
        const float r2 = dx * dx + dy * dy + dz * dz;
        const float t = h2 - r2;
        const float vol = r2 < h2 ? c_inv_rho[j] : 0.0f;  // m/rho_j, m folded into the scales
        const float wg = vol * t * t;
        nx += wg * dx, ny += wg * dy, nz += wg * dz;
        lap += vol * t * (3 * h2 - 7 * r2);
      }
      const Eigen::Vector3f n = grad_scale * Eigen::Vector3f(nx, ny, nz);
      const float len = n.norm();
      Eigen::Vector3f a = Eigen::Vector3f::Zero();
      if (len > threshold) a = (-sigma * lap_scale * lap / len * f.inv_density[i]) * n;
      ctx.surface_accel[i] = a;
    }
  });
}

}  // namespace sph
