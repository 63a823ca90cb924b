#include <cmath>

#include "stages.h"

namespace sph {

void sort_by_cell(StageContext& ctx) {
  Particles& ps = ctx.particles;
  ctx.grid.build(ps.position, ctx.kernels.poly6.h, ctx.order);
  ps.reorder(ctx.order);
  const std::ptrdiff_t n = std::ptrdiff_t(ps.size());
  ctx.fields.resize(ps.size());
  FluidFields& f = ctx.fields;
#pragma omp parallel for schedule(static) if (n > 20000)
  for (std::ptrdiff_t i = 0; i < n; ++i) {
    f.x[i] = ps.position[i].x();
    f.y[i] = ps.position[i].y();
    f.z[i] = ps.position[i].z();
  }
  ctx.ghosts.build(ps, ctx.box, ctx.kernels.poly6.h, ctx.grid, float(ctx.params.wall_slip));
}

void compute_density(StageContext& ctx) {
  Particles& ps = ctx.particles;
  FluidFields& f = ctx.fields;
  const DensityKernel& w = ctx.kernels.density;
  const float scale = ctx.mass * w.value_coef;
  const float k = float(ctx.params.stiffness);
  const float rho0 = float(ctx.params.rest_density);
  const bool clamp = ctx.params.clamp_negative_pressure != 0;
  const FluidFields& g = ctx.ghosts.fields;
  for_each_cell(ctx.grid, ctx.buffers, [&](int c, CandidateBuffer& buf) {
    // The vector loops' constants are locals of the body (docs/design.md, "Pair loops": a
    // captured reference is reloaded in every lane by GCC's omp simd, as a gather).
    const float h2 = w.h2, core2 = w.core2;
    const float self_correction = w.cusp(0.0f) - h2 * h2 * h2;  // the particle's own term, r = 0
    const auto [cx, cy, cz] =
        buf.gather(ctx.grid, c, ctx.ghosts.cell_start,
                   std::array{column(f, g, &FluidFields::x), column(f, g, &FluidFields::y),
                              column(f, g, &FluidFields::z)});
    const std::size_t m = buf.size();
    for (std::uint32_t i = ctx.grid.cell_begin(c); i < ctx.grid.cell_end(c); ++i) {
      const float xi = f.x[i], yi = f.y[i], zi = f.z[i];
      // Poly6 for every pair in the vector loop; the cusp inside r* (DensityKernel) as a
      // correction afterwards. The particle itself is always inside, at a known correction; other
      // pairs that close are rare (none at rest, where the spacing is h/2 > r*), so the second pass
      // with its square root runs only when the first saw one (docs/design.md, "Pair loops").
      float sum = 0, close = 0;
#pragma omp simd reduction(+ : sum, close)
      for (std::size_t j = 0; j < m; ++j) {
        const float dx = xi - cx[j], dy = yi - cy[j], dz = zi - cz[j];
        const float r2 = dx * dx + dy * dy + dz * dz;
        const float t = h2 - r2;
        sum += r2 < h2 ? t * t * t : 0.0f;
        close += r2 < core2 ? 1.0f : 0.0f;
      }
      if (close > 1.5f) {  // besides the particle itself
#pragma omp simd reduction(+ : sum)
        for (std::size_t j = 0; j < m; ++j) {
          const float dx = xi - cx[j], dy = yi - cy[j], dz = zi - cz[j];
          const float r2 = dx * dx + dy * dy + dz * dz;
          const float t = h2 - r2;
          sum += r2 < core2 ? w.cusp(std::sqrt(r2)) - t * t * t : 0.0f;
        }
      } else {
        sum += self_correction;
      }
      const float rho = scale * sum;  // > 0: the particle itself always counts
      float p = k * (rho - rho0);
      if (clamp && p < 0) p = 0;
      ps.density[i] = rho;
      ps.pressure[i] = p;
      f.inv_density[i] = 1.0f / rho;
      f.pressure_density[i] = p / rho;
    }
  });
  ctx.ghosts.copy_from_sources(f);
}

}  // namespace sph
