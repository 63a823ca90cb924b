#include <algorithm>
#include <array>
#include <cmath>

#include "stages.h"

namespace sph {

namespace {

// The surface layer, in units of a flat face's outermost |n| h (surface_calibration.h). At support
// ratio 2 and 3 the next layer in has 0 and 0.32 of it, so the ramp takes the outermost layer and
// leaves the bulk, whose |n| is only the noise of the particle arrangement; at 4 the second layer
// (0.57) takes part too, and the calibrated weight accounts for it.
constexpr float kLayerLow = 0.3f, kLayerHigh = 0.8f;

// Passes 2 and 3: on_layer(columns, m, i) for every particle i in the surface layer, with the m
// gathered values of the given columns over its cell's neighbourhood (fluid only: the ghosts carry no normals), and
// off_layer(i) for every other particle. Cells without a surface particle skip the gather.
template <std::size_t N, class Off, class On>
void for_each_layer_particle(StageContext& ctx, const std::array<Column, N>& columns,
                             Off&& off_layer, On&& on_layer) {
  const std::vector<float>& layer = ctx.surface.layer;
  for_each_cell(ctx.grid, ctx.buffers, [&](int c, CandidateBuffer& buf) {
    const std::uint32_t begin = ctx.grid.cell_begin(c), end = ctx.grid.cell_end(c);
    bool any = false;
    for (std::uint32_t i = begin; i < end && !any; ++i) any = layer[i] > 0;
    if (!any) {
      for (std::uint32_t i = begin; i < end; ++i) off_layer(i);
      return;
    }
    const Gathered<N> gathered = buf.gather(ctx.grid, c, {}, columns);
    for (std::uint32_t i = begin; i < end; ++i) {
      if (layer[i] > 0)
        on_layer(gathered, buf.size(), i);
      else
        off_layer(i);
    }
  });
}

inline float layer_ramp(float relative) {
  const float t = std::clamp((relative - kLayerLow) / (kLayerHigh - kLayerLow), 0.0f, 1.0f);
  return t * t * (3 - 2 * t);
}

}  // namespace

void compute_surface_tension(StageContext& ctx) {
  Particles& ps = ctx.particles;
  FluidFields& f = ctx.fields;
  const FluidFields& g = ctx.ghosts.fields;
  SurfaceFields& sf = ctx.surface;
  const std::size_t n_particles = ps.size();
  ctx.surface_accel.resize(n_particles);
  sf.resize(n_particles);
  const Poly6Kernel& k = ctx.kernels.poly6;
  const float h = k.h, h2 = k.h2;
  // V = m/rho0 for every particle: with m/rho_j the thin outer layer's large volumes would make c
  // exceed 1 just beneath it, and n there would point out of the fluid.
  const float grad_scale = ctx.mass / float(ctx.params.rest_density) * k.gradient_coef;
  const float threshold = float(ctx.params.surface_threshold);
  const float layer_scale = h / ctx.surface_layer_length;

  // Pass 1: n_i = grad c = sum_j V grad W_ij over fluid and ghosts (the ghosts make the walls wet:
  // the colour field runs on through them, so no surface force pulls the fluid off a wall), its
  // length and the layer weight s_i.
  for_each_cell(ctx.grid, ctx.buffers, [&](int c, CandidateBuffer& buf) {
    const auto [cx, cy, cz] =
        buf.gather(ctx.grid, c, ctx.ghosts.cell_start,
                   std::array{column(f, g, &FluidFields::x), column(f, g, &FluidFields::y),
                              column(f, g, &FluidFields::z)});
    const std::size_t m = buf.size();
    for (std::uint32_t i = ctx.grid.cell_begin(c); i < ctx.grid.cell_end(c); ++i) {
      const float xi = f.x[i], yi = f.y[i], zi = f.z[i];
      float nx = 0, ny = 0, nz = 0;
#pragma omp simd reduction(+ : nx, ny, nz)
      for (std::size_t j = 0; j < m; ++j) {
        const float dx = xi - cx[j], dy = yi - cy[j], dz = zi - cz[j];
        const float r2 = dx * dx + dy * dy + dz * dz;
        const float t = h2 - r2;
        const float wg = r2 < h2 ? t * t : 0.0f;
        nx += wg * dx, ny += wg * dy, nz += wg * dz;
      }
      const Eigen::Vector3f n = grad_scale * Eigen::Vector3f(nx, ny, nz);
      const float len = n.norm();
      const float s = len > threshold ? layer_ramp(len * layer_scale) : 0.0f;
      const Eigen::Vector3f unit = s > 0 ? Eigen::Vector3f(n / len) : Eigen::Vector3f::Zero();
      sf.nx[i] = unit.x(), sf.ny[i] = unit.y(), sf.nz[i] = unit.z();
      sf.length[i] = len;
      sf.layer[i] = s;
    }
  });

  // Pass 2: kappa_i = -div n_hat over the surface neighbours (weights s_j), renormalised over the
  // neighbours that are there (Morris 2000), in the tangent plane:
  //   div_s n_hat = 2 sum_j V (n_j - n_i) . grad W_ij / (-sum_j V (x_ij . grad W_ij)_tangential).
  // V and the gradient coefficient cancel; n_hat points into the fluid, so a ball has kappa > 0.
  // Fluid neighbours only: the ghosts carry no normals, and the renormalisation covers the wall
  // side as it covers the gas side.
  const float kappa_max = 2.0f / h;  // a radius of curvature below h/2 is not resolved
  for_each_layer_particle(
      ctx,
      std::array{Column{f.x.data()}, Column{f.y.data()}, Column{f.z.data()}, Column{sf.nx.data()},
                 Column{sf.ny.data()}, Column{sf.nz.data()}, Column{sf.layer.data()}},
      [&](std::uint32_t i) { sf.kappa[i] = 0; },
      [&](const Gathered<7>& cols, std::size_t m, std::uint32_t i) {
        const auto [cx, cy, cz, cnx, cny, cnz, cs] = cols;
        const float xi = f.x[i], yi = f.y[i], zi = f.z[i];
        const float nxi = sf.nx[i], nyi = sf.ny[i], nzi = sf.nz[i];
        float num = 0, den = 0;
#pragma omp simd reduction(+ : num, den)
        for (std::size_t j = 0; j < m; ++j) {
          const float dx = xi - cx[j], dy = yi - cy[j], dz = zi - cz[j];
          const float r2 = dx * dx + dy * dy + dz * dz;
          const float t = h2 - r2;
          const float w = r2 < h2 ? cs[j] * t * t : 0.0f;
          const float normal_part = nxi * dx + nyi * dy + nzi * dz;
          num += w * ((cnx[j] - nxi) * dx + (cny[j] - nyi) * dy + (cnz[j] - nzi) * dz);
          den += w * (r2 - normal_part * normal_part);
        }
        sf.kappa[i] = den > 0 ? std::clamp(2 * num / den, -kappa_max, kappa_max) : 0.0f;
      });

  // Pass 3: kappa smoothed over the surface neighbours (the single-particle estimate is noisy),
  // then the continuum surface force f = w sigma kappa s n (Brackbill, Kothe & Zemach 1992), with
  // w = ctx.surface_weight for the missing gas side (surface_calibration.h).
  const float sigma_w = float(ctx.params.surface_tension) * ctx.surface_weight;
  for_each_layer_particle(
      ctx,
      std::array{Column{f.x.data()}, Column{f.y.data()}, Column{f.z.data()},
                 Column{sf.kappa.data()}, Column{sf.layer.data()}},
      [&](std::uint32_t i) { ctx.surface_accel[i].setZero(); },
      [&](const Gathered<5>& cols, std::size_t m, std::uint32_t i) {
        const auto [cx, cy, cz, ck, cs] = cols;
        const float xi = f.x[i], yi = f.y[i], zi = f.z[i];
        float num = 0, den = 0;
#pragma omp simd reduction(+ : num, den)
        for (std::size_t j = 0; j < m; ++j) {
          const float dx = xi - cx[j], dy = yi - cy[j], dz = zi - cz[j];
          const float r2 = dx * dx + dy * dy + dz * dz;
          const float t = h2 - r2;
          const float w = r2 < h2 ? cs[j] * t * t * t : 0.0f;
          num += w * ck[j];
          den += w;
        }
        const float kappa = den > 0 ? num / den : 0.0f;
        const float scale = sigma_w * kappa * sf.layer[i] * sf.length[i] * f.inv_density[i];
        ctx.surface_accel[i] = scale * Eigen::Vector3f(sf.nx[i], sf.ny[i], sf.nz[i]);
      });
}

}  // namespace sph
