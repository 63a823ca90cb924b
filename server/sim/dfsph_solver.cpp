#include "dfsph_solver.h"

#include <omp.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

namespace sph {
namespace {

// The warm starts apply this fraction of the last solve's kappa before the first correction: the
// full stiffness for the density solve (at rest it is the hydrostatic pressure, the same from
// step to step), half for the divergence solve, whose source changes sign from step to step where
// the flow turns (Bender & Koschier 2017, Sect. 4.3, warm start both; the factors were chosen by
// the iteration counts of tests/sim/dfsph_test.cpp: Dfsph.WarmStartCutsIterations).
constexpr float kWarmDensity = 1.0f;
constexpr float kWarmDivergence = 0.5f;

// Relaxation of the Jacobi corrections. alpha is the exact diagonal of the system for a particle
// away from walls (Bender & Koschier 2015, eq. 11), and there the unrelaxed iteration converges
// with the cubic spline (with the poly6-based kernel it diverged on the alternating mode). Where
// the fluid strikes a wall, its mirror images move with it and the couplings grow: at a fixed 0.7
// the iteration diverged there (a 3.7k-particle dam break hitting the far wall reached 2.6 rho0
// with both solves at their cap), while 0.5 everywhere lets a column at rest creep (0.021 m/s).
// So a solve starts unrelaxed and halves its relaxation, down to kMinRelaxation, whenever its
// error grows. Halving only after two growths in a row let the fastest rotating tank blow up
// from 1.0 and, from 0.7, stopped a third of the built-in dam break's solves at the cap at 20k.
// Figures in the README's DFSPH section; tests/sim/dfsph_impact_test.cpp,
// DfsphScene.ColumnAtRestIsHydrostaticAndStill and
// DfsphScene.NoParticleGetsBeyondTheWallsOfTheFastestRotatingTank hold it.
constexpr float kRelaxation = 1.0f;
constexpr float kMinRelaxation = 0.2f;

// A particle with fewer neighbours (itself and ghosts included) than this fraction of a full
// lattice neighbourhood, 4/3 pi (h/d)^3, is at the free surface: the divergence solve leaves it
// alone, since its D rho/Dt mixes the flow with the missing neighbours (SPlisHSPlasH's DFSPH does
// the same with a fixed count of 20 at h = 2 d; 0.6 of 33.5 is that count).
constexpr double kSparseFraction = 0.6;

// The iterations' passes over the pair list cost about 10 ns per particle: below this many
// particles a parallel region's start and barrier cost more than the pass.
constexpr std::ptrdiff_t kParallelBelow = 4000;

// The pair geometry every loop shares: with d = x_i - x_j and r^2 = |d|^2,
//   m grad W_ij = G s(r^2) d,  G = m gradient_coef,  s = CubicSplineKernel::slope(r^2),
// written branch-free for the vector loops.
struct PairShape {
  float h2, inv_h;
  explicit PairShape(const CubicSplineKernel& w) : h2(w.h2), inv_h(w.inv_h) {}
  float operator()(float r2) const {
    const float r = std::sqrt(r2), q = r * inv_h, t = 1 - q;
    const float s = q <= 0.5f ? (3 * q - 2) * inv_h : -t * t / std::max(r, 1e-30f);
    return r2 < h2 ? s : 0.0f;
  }
};

// Columns of the positions and velocities of fluid and ghosts.
std::array<Column, 6> position_velocity(const FluidFields& f, const FluidFields& g) {
  using F = FluidFields;
  return {column(f, g, &F::x),  column(f, g, &F::y),  column(f, g, &F::z),
          column(f, g, &F::vx), column(f, g, &F::vy), column(f, g, &F::vz)};
}

// source_i = sum_j m (v_i - v_j) . grad W_ij = D rho_i / Dt (2017, eq. 8), from fields.v* and
// the ghosts' velocities, over the sub-step's pairs. Returns the sum of each(i, D rho_i/Dt).
template <class Each>
double density_rate(StageContext& ctx, const PairList& pl, Each&& each) {
  const FluidFields& f = ctx.fields;
  const FluidFields& g = ctx.ghosts.fields;
  const std::ptrdiff_t n = std::ptrdiff_t(f.x.size());
  double total = 0;
#pragma omp parallel for schedule(static) reduction(+ : total) if (n > kParallelBelow)
  for (std::ptrdiff_t i = 0; i < n; ++i) {
    const float vxi = f.vx[i], vyi = f.vy[i], vzi = f.vz[i];
    float sum = 0;
    const std::uint32_t a = pl.start[i], b = pl.ghost_begin[i], e = pl.start[i + 1];
#pragma omp simd reduction(+ : sum)
    for (std::uint32_t k = a; k < b; ++k) {
      const std::uint32_t j = pl.j[k];
      sum += (vxi - f.vx[j]) * pl.gx[k] + (vyi - f.vy[j]) * pl.gy[k] + (vzi - f.vz[j]) * pl.gz[k];
    }
#pragma omp simd reduction(+ : sum)
    for (std::uint32_t k = b; k < e; ++k) {
      const std::uint32_t j = pl.j[k];
      sum += (vxi - g.vx[j]) * pl.gx[k] + (vyi - g.vy[j]) * pl.gy[k] + (vzi - g.vz[j]) * pl.gz[k];
    }
    total += each(std::uint32_t(i), sum);
  }
  return total;
}

// v_i -= sum_j m (q_i + q_j) grad W_ij with q = kappa dt / rho (2017, eq. 9 with the dt taken
// into q), over fluid and ghosts (ghost_q: their source's q).
void correct_velocities(StageContext& ctx, const DfsphFields& df) {
  FluidFields& f = ctx.fields;
  const PairList& pl = df.pairs;
  const std::ptrdiff_t n = std::ptrdiff_t(f.x.size());
#pragma omp parallel for schedule(static) if (n > kParallelBelow)
  for (std::ptrdiff_t i = 0; i < n; ++i) {
    const float qi = df.q[i];
    float ax = 0, ay = 0, az = 0;
    const std::uint32_t a = pl.start[i], b = pl.ghost_begin[i], e = pl.start[i + 1];
#pragma omp simd reduction(+ : ax, ay, az)
    for (std::uint32_t k = a; k < b; ++k) {
      const float w = qi + df.q[pl.j[k]];
      ax += w * pl.gx[k], ay += w * pl.gy[k], az += w * pl.gz[k];
    }
#pragma omp simd reduction(+ : ax, ay, az)
    for (std::uint32_t k = b; k < e; ++k) {
      const float w = qi + df.ghost_q[pl.j[k]];
      ax += w * pl.gx[k], ay += w * pl.gy[k], az += w * pl.gz[k];
    }
    f.vx[i] -= ax;
    f.vy[i] -= ay;
    f.vz[i] -= az;
  }
}

void spread_q_to_ghosts(StageContext& ctx, DfsphFields& df) {
  const WallGhosts& gh = ctx.ghosts;
  df.ghost_q.resize(gh.size());
  const std::ptrdiff_t n = std::ptrdiff_t(gh.size());
#pragma omp parallel for schedule(static) if (n > 20000)
  for (std::ptrdiff_t k = 0; k < n; ++k) {
    const std::uint32_t source = gh.source[k];
    if (!(source & WallGhosts::kBodyEntry)) {
      df.ghost_q[k] = df.q[source];
      continue;
    }
    // A body's boundary particle: its fluid neighbours' average (bodies.h).
    float q = 0;
    for (std::uint32_t u = gh.body_start[k]; u < gh.body_start[k + 1]; ++u)
      q += gh.body_weight[u] * df.q[gh.body_fluid[u]];
    df.ghost_q[k] = q;
  }
}

void velocities_to_fields(StageContext& ctx) {
  const Particles& ps = ctx.particles;
  FluidFields& f = ctx.fields;
  const std::ptrdiff_t n = std::ptrdiff_t(ps.size());
#pragma omp parallel for schedule(static) if (n > 20000)
  for (std::ptrdiff_t i = 0; i < n; ++i) {
    f.vx[i] = ps.velocity[i].x();
    f.vy[i] = ps.velocity[i].y();
    f.vz[i] = ps.velocity[i].z();
  }
  ctx.ghosts.refresh_velocities(f, ctx.box, 1.0f);
}

void fields_to_velocities(StageContext& ctx) {
  Particles& ps = ctx.particles;
  const FluidFields& f = ctx.fields;
  const std::ptrdiff_t n = std::ptrdiff_t(ps.size());
#pragma omp parallel for schedule(static) if (n > 20000)
  for (std::ptrdiff_t i = 0; i < n; ++i)
    ps.velocity[i] = Eigen::Vector3f(f.vx[i], f.vy[i], f.vz[i]);
}

// The iteration both solves share (2017, Algorithms 2 and 3), as a projected Jacobi iteration
// on the unilateral constraint "rho* <= rho0 with p >= 0" (the pressure of a liquid pushes, never
// pulls): measure each source, stop at the tolerance or the cap, else one correction with
// q_i = source_i alpha_i q_scale / rho_i, added to the accumulated stiffness kappa_i = sum q_i / dt
// (the warm start of the next solve) but not below kappa_i = 0. The paper clamps the source at 0
// instead; with a warm start that can only add pressure, and a warm-started pressure the flow no
// longer needs (the fluid has turned) would then stay and pump energy in. Here it is taken back.
// The error is the mean |source| over the particles where the constraint is active (compressed,
// or pushing), scaled by error_scale.
// measure(i, rate) returns the (unclamped) source of particle i from its D rho/Dt.
template <class Measure>
SolveResult iterate(StageContext& ctx, DfsphFields& df, std::vector<float>& kappa, double dt,
                    float warm, float q_scale, double error_scale, double tol, int max_iterations,
                    bool warm_start, Measure&& measure) {
  Particles& ps = ctx.particles;
  const std::ptrdiff_t n = std::ptrdiff_t(ps.size());
  const float fdt = float(dt);
  SolveResult result;
  if (n == 0) return result;
  if (warm_start) {
    // 2017, Sect. 4.3: the last step's kappa as the first correction.
    bool any = false;
#pragma omp parallel for schedule(static) reduction(|| : any) if (n > 20000)
    for (std::ptrdiff_t i = 0; i < n; ++i) {
      kappa[i] *= warm;
      df.q[i] = kappa[i] * fdt;
      any = any || df.q[i] != 0;
    }
    if (any) {
      spread_q_to_ghosts(ctx, df);
      correct_velocities(ctx, df);
      ctx.ghosts.refresh_velocities(ctx.fields, ctx.box, 1.0f);
    }
  } else {
    std::fill(kappa.begin(), kappa.end(), 0.0f);
  }
  float omega = kRelaxation;
  double last_error = std::numeric_limits<double>::infinity();
  for (;;) {
    const double sum = density_rate(ctx, df.pairs, [&](std::uint32_t i, float rate) {
      const float s = measure(i, rate);
      df.source[i] = s;
      return s > 0 || kappa[i] > 0 ? double(std::abs(s)) : 0.0;
    });
    result.error = sum / double(n) * error_scale;
    if (result.error <= tol) break;
    if (result.iterations >= max_iterations) {
      result.capped = true;
      break;
    }
    if (result.error > last_error) omega = std::max(omega * 0.5f, kMinRelaxation);
    last_error = result.error;
#pragma omp parallel for schedule(static) if (n > 20000)
    for (std::ptrdiff_t i = 0; i < n; ++i) {
      const float q = omega * df.source[i] * df.alpha[i] * q_scale * ctx.fields.inv_density[i];
      const float next = std::max(kappa[i] + q / fdt, 0.0f);
      df.q[i] = (next - kappa[i]) * fdt;
      kappa[i] = next;
    }
    spread_q_to_ghosts(ctx, df);
    correct_velocities(ctx, df);
    ctx.ghosts.refresh_velocities(ctx.fields, ctx.box, 1.0f);
    ++result.iterations;
  }
  return result;
}

}  // namespace

void compute_density(StageContext& ctx, const CubicSplineKernel& w) {
  Particles& ps = ctx.particles;
  FluidFields& f = ctx.fields;
  const float h2 = w.h2, inv_h = w.inv_h;
  const float scale = ctx.mass * w.value_coef;
  const FluidFields& g = ctx.ghosts.fields;
  for_each_cell(ctx.grid, ctx.buffers, [&](int c, CandidateBuffer& buf) {
    const auto [cx, cy, cz] =
        buf.gather(ctx.grid, c, ctx.ghosts.cell_start,
                   std::array{column(f, g, &FluidFields::x), column(f, g, &FluidFields::y),
                              column(f, g, &FluidFields::z)});
    const std::size_t m = buf.size();
    for (std::uint32_t i = ctx.grid.cell_begin(c); i < ctx.grid.cell_end(c); ++i) {
      const float xi = f.x[i], yi = f.y[i], zi = f.z[i];
      float sum = 0;
#pragma omp simd reduction(+ : sum)
      for (std::size_t j = 0; j < m; ++j) {
        const float dx = xi - cx[j], dy = yi - cy[j], dz = zi - cz[j];
        const float r2 = dx * dx + dy * dy + dz * dz;
        const float q = std::sqrt(r2) * inv_h, t = 1 - q;
        const float wq = q <= 0.5f ? 6 * q * q * (q - 1) + 1 : 2 * t * t * t;
        sum += r2 < h2 ? wq : 0.0f;
      }
      const float rho = scale * sum;  // > 0: the particle itself always counts
      ps.density[i] = rho;
      f.inv_density[i] = 1.0f / rho;
      f.pressure_density[i] = 0;
    }
  });
  ctx.ghosts.copy_from_sources(f);
}

void compute_alpha(StageContext& ctx, DfsphFields& df) {
  Particles& ps = ctx.particles;
  const FluidFields& f = ctx.fields;
  const FluidFields& g = ctx.ghosts.fields;
  const std::size_t n = ps.size();
  df.resize(n);
  velocities_to_fields(ctx);
  const PairShape shape(ctx.kernels.cubic);
  const float G = ctx.mass * ctx.kernels.cubic.gradient_coef;
  const float h2 = ctx.kernels.cubic.h2;
  const double ratio = ctx.params.support_ratio;
  const float sparse_below =
      float(kSparseFraction * 4.0 / 3.0 * std::numbers::pi * ratio * ratio * ratio);
  const NeighbourGrid& grid = ctx.grid;
  const std::span<const std::uint32_t> ghost_starts = ctx.ghosts.cell_start;
  PairList& pl = df.pairs;
  pl.start.assign(n + 1, 0);
  pl.ghost_begin.resize(n);
  const int cells = grid.cell_count();

  // Count pass (fill = false): start[i + 1] = the pairs of i. Fill pass: the pairs from start[i],
  // the fluid's first, and alpha from their gradients.
  auto pass = [&](bool fill) {
#pragma omp parallel for schedule(dynamic, 16)
    for (int c = 0; c < cells; ++c) {
      if (grid.cell_end(c) == grid.cell_begin(c)) continue;
      const CellRanges ranges(grid, c, ghost_starts);
      const auto& fr = ranges.fluid;
      const auto& gr = ranges.ghost;
      const int nf = ranges.fluid_count, ng = ranges.ghost_count;
      for (std::uint32_t i = grid.cell_begin(c); i < grid.cell_end(c); ++i) {
        const float xi = f.x[i], yi = f.y[i], zi = f.z[i];
        std::uint32_t k = fill ? pl.start[i] : 0;
        float sx = 0, sy = 0, sz = 0, sq = 0;
        auto visit = [&](const FluidFields& src, std::uint32_t j) {
          const float dx = xi - src.x[j], dy = yi - src.y[j], dz = zi - src.z[j];
          const float r2 = dx * dx + dy * dy + dz * dz;
          if (!(r2 < h2)) return;
          if (fill) {
            const float w = G * shape(r2);
            const float gx = w * dx, gy = w * dy, gz = w * dz;
            pl.j[k] = j;
            pl.gx[k] = gx, pl.gy[k] = gy, pl.gz[k] = gz;
            sx += gx, sy += gy, sz += gz;
            sq += gx * gx + gy * gy + gz * gz;
          }
          ++k;
        };
        for (int r = 0; r < nf; ++r)
          for (std::uint32_t j = fr[r].begin; j < fr[r].end; ++j)
            if (j != i) visit(f, j);
        if (fill) pl.ghost_begin[i] = k;
        for (int r = 0; r < ng; ++r)
          for (std::uint32_t j = gr[r].begin; j < gr[r].end; ++j) visit(g, j);
        if (!fill) {
          pl.start[i + 1] = k;
          continue;
        }
        // 2015, eq. 11: the i-th row's diagonal of the Jacobi step.
        const float denominator = sx * sx + sy * sy + sz * sz + sq;
        const std::uint32_t count = k - pl.start[i] + 1;  // the particle itself included
        df.alpha[i] = count > 1 && denominator > 0 ? ps.density[i] / denominator : 0.0f;
        df.sparse[i] = float(count) < sparse_below ? 1 : 0;
      }
    }
  };
  pass(false);
  for (std::size_t i = 0; i < n; ++i) pl.start[i + 1] += pl.start[i];
  const std::size_t pairs = pl.start[n];
  for (auto* v : {&pl.gx, &pl.gy, &pl.gz}) v->resize(pairs);
  pl.j.resize(pairs);
  pass(true);
}

SolveResult divergence_solve(StageContext& ctx, DfsphFields& df, double dt, double tol,
                             int max_iterations, bool warm) {
  // kappa^v_i = (1/dt) (D rho_i/Dt) alpha_i (2017, eq. 10 of the 2015 paper), so q = kappa^v dt /
  // rho = source alpha / rho: q_scale 1. Error: mean (D rho/Dt) dt / rho0.
  const float rho0 = float(ctx.params.rest_density);
  // Particles at the free surface (too few neighbours) take no part: no source, no stiffness.
  std::vector<float>& kappa = ctx.particles.dfsph_divergence_kappa;
  for (std::size_t i = 0; i < kappa.size(); ++i)
    if (df.sparse[i]) kappa[i] = 0;
  SolveResult r =
      iterate(ctx, df, kappa, dt, kWarmDivergence, 1.0f, dt / rho0, tol, max_iterations, warm,
              [&](std::uint32_t i, float rate) { return df.sparse[i] ? 0.0f : rate; });
  fields_to_velocities(ctx);
  return r;
}

SolveResult density_solve(StageContext& ctx, DfsphFields& df, double dt, double tol,
                          int max_iterations, bool warm) {
  Particles& ps = ctx.particles;
  velocities_to_fields(ctx);
  // kappa_i = (rho*_i - rho0) alpha_i / dt^2 (2015, eq. 12 of the 2017 paper's Algorithm 3), so
  // q = kappa dt / rho = source alpha / (dt rho): q_scale 1/dt. Error: mean (rho* - rho0)/rho0.
  const float rho0 = float(ctx.params.rest_density);
  const float fdt = float(dt);
  SolveResult r = iterate(ctx, df, ps.dfsph_density_kappa, dt, kWarmDensity, 1.0f / fdt, 1.0 / rho0,
                          tol, max_iterations, warm, [&](std::uint32_t i, float rate) {
                            return ps.density[i] + fdt * rate - rho0;
                          });
  fields_to_velocities(ctx);
  // p_i = kappa_i rho_i, kappa_i = (kappa/rho)_i rho_i: the pressure the solve applied.
  const std::ptrdiff_t n = std::ptrdiff_t(ps.size());
#pragma omp parallel for schedule(static) if (n > 20000)
  for (std::ptrdiff_t i = 0; i < n; ++i)
    ps.pressure[i] = ps.dfsph_density_kappa[i] * ps.density[i] * ps.density[i];
  return r;
}

}  // namespace sph
