#include "dfsph_solver.h"

#include <omp.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>
#include <utility>

#include "parallel.h"

#if defined(__AVX2__) && defined(__FMA__)
#include <immintrin.h>
#endif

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

// Where the lists' padding entry sits (neighbour_list.h: dummy()): r^2 ~ 3e30, finite and far
// beyond h^2.
constexpr float kFarAway = 1e15f;

constexpr std::uint32_t kB = PairList::kBlock;

// The calling thread's share of particles [0, n) for a pass over the pairs: contiguous ranges with
// about the same number of pairs each (a static split by particles left one thread waiting for
// the other: libgomp's spin was a fifth of a DFSPH run's samples).
std::pair<std::ptrdiff_t, std::ptrdiff_t> pair_share(const PairList& pl, std::ptrdiff_t n) {
  const int t = omp_get_thread_num(), threads = omp_get_num_threads();
  const auto at = [&](int k) -> std::ptrdiff_t {
    if (k >= threads) return n;
    const std::uint64_t target =
        std::uint64_t(pl.start[std::size_t(n)]) * std::uint64_t(k) / std::uint64_t(threads);
    return std::lower_bound(pl.start.begin(), pl.start.begin() + n, target) - pl.start.begin();
  };
  return {at(t), at(t + 1)};
}

// The calling thread's share of the fluid's n entries for the per-particle loops of a solve: the
// pair passes' (pair_share) once this sub-step's pair list is built, so that each core writes the
// records and sources its own passes then read as their particle i and they stay in its cache;
// before it (compute_alpha's first copy of the velocities) an even split. With static shares
// instead, the entries between the two splits moved between the cores every correction: the
// built-in scene ran at 0.182-0.201 of real time against 0.221-0.226, the same run bit for bit
// (docs/performance.md, "Two threads against one").
std::pair<std::ptrdiff_t, std::ptrdiff_t> fluid_share(const PairList& pl, std::ptrdiff_t n) {
  if (pl.start.size() == std::size_t(n) + 1) return pair_share(pl, n);
  const std::ptrdiff_t t = omp_get_thread_num(), threads = omp_get_num_threads();
  return {n * t / threads, n * (t + 1) / threads};
}

// A record's velocity and its s = v . x (SolveRecord).
inline void set_velocity(SolveRecord& r, float vx, float vy, float vz) {
  r.vx = vx, r.vy = vy, r.vz = vz;
  r.s = vx * r.x + vy * r.y + vz * r.z;
}

// The records' velocities, from fields.v* (fluid_share) and the ghosts' (static shares), after
// every change of either, relative to the solve's reference velocity (DfsphFields::vref); the
// dummy's stay at rest.
void unify_velocities(StageContext& ctx, DfsphFields& df) {
  const FluidFields& f = ctx.fields;
  const FluidFields& g = ctx.ghosts.fields;
  const std::ptrdiff_t n = std::ptrdiff_t(f.vx.size());
  const std::ptrdiff_t ghosts = std::ptrdiff_t(ctx.ghosts.size());
  SolveRecord* r = df.records.data();
  const float ux = df.vref[0], uy = df.vref[1], uz = df.vref[2];
#pragma omp parallel if (n + ghosts > kParallelAbove)
  {
    for (auto [i, e] = fluid_share(df.pairs, n); i < e; ++i)
      set_velocity(r[i], f.vx[i] - ux, f.vy[i] - uy, f.vz[i] - uz);
#pragma omp for schedule(static) nowait
    for (std::ptrdiff_t k = 0; k < ghosts; ++k)
      set_velocity(r[n + k], g.vx[k] - ux, g.vy[k] - uy, g.vz[k] - uz);
  }
}

// The records' q from df.q: the fluid's n (df.alpha's count) in fluid_share, then the ghosts'
// (spread_q_to_ghosts).
void q_to_records(DfsphFields& df) {
  const std::ptrdiff_t total = std::ptrdiff_t(df.records.size()) - 1;
  const std::ptrdiff_t n = std::ptrdiff_t(df.alpha.size());
  SolveRecord* r = df.records.data();
#pragma omp parallel if (total > kParallelAbove)
  {
    for (auto [i, e] = fluid_share(df.pairs, n); i < e; ++i) r[i].q = df.q[std::size_t(i)];
#pragma omp for schedule(static) nowait
    for (std::ptrdiff_t k = n; k < total; ++k) r[k].q = df.q[std::size_t(k)];
  }
}

#if defined(__AVX2__) && defined(__FMA__)
static_assert(kB == 8, "one __m256 a block");
static_assert(sizeof(SolveRecord) == 32);
// The sum of the 8 lanes.
inline float lane_sum(__m256 v) {
  const __m128 s = _mm_add_ps(_mm256_castps256_ps128(v), _mm256_extractf128_ps(v, 1));
  const __m128 t = _mm_add_ps(s, _mm_movehl_ps(s, s));
  return _mm_cvtss_f32(_mm_add_ss(t, _mm_shuffle_ps(t, t, 1)));
}

// Four consecutive floats at `offset` of the 8 records of jk, as four vectors (one float of every
// record each): 8 loads and a 4 x 8 transpose, about a third of the cost of four gathers on this
// core (docs/performance.md).
struct Quad {
  __m256 a, b, c, d;
};
inline Quad load_quad(const SolveRecord* records, const std::uint32_t* jk, int offset) {
  const float* base = reinterpret_cast<const float*>(records) + offset;
  const auto row = [&](int lo, int hi) {
    return _mm256_insertf128_ps(_mm256_castps128_ps256(_mm_loadu_ps(base + 8 * jk[lo])),
                                _mm_loadu_ps(base + 8 * jk[hi]), 1);
  };
  const __m256 r04 = row(0, 4), r15 = row(1, 5), r26 = row(2, 6), r37 = row(3, 7);
  const __m256 t0 = _mm256_unpacklo_ps(r04, r15), t1 = _mm256_unpackhi_ps(r04, r15);
  const __m256 t2 = _mm256_unpacklo_ps(r26, r37), t3 = _mm256_unpackhi_ps(r26, r37);
  return {_mm256_shuffle_ps(t0, t2, _MM_SHUFFLE(1, 0, 1, 0)),
          _mm256_shuffle_ps(t0, t2, _MM_SHUFFLE(3, 2, 3, 2)),
          _mm256_shuffle_ps(t1, t3, _MM_SHUFFLE(1, 0, 1, 0)),
          _mm256_shuffle_ps(t1, t3, _MM_SHUFFLE(3, 2, 3, 2))};
}
#endif

// source_i = sum_j m (v_i - v_j) . grad W_ij = D rho_i / Dt (2017, eq. 8) with m grad W_ij =
// w_ij (x_i - x_j), over the sub-step's pairs (fluid and ghosts; the particle itself and the
// padding have w = 0). Returns the sum of each(i, D rho_i/Dt).
// Expanded, sum_j w_ij (v_i - v_j) . (x_i - x_j) = v_i . g_i - x_i . sum_j w_ij v_j +
// sum_j w_ij s_j with g_i = sum_j w_ij (x_i - x_j) (DfsphFields::gx, fixed over the sub-step)
// and s_j = v_j . x_j (SolveRecord::s): the pass reads four floats of a neighbour (its velocity
// and s) instead of eight: the density solve at 20k took 7.5 ms a sub-step against 8.3
// (docs/performance.md, "DFSPH: the rate pass"). The sum is the same for velocities relative to
// any uniform one, and the records hold them relative to the fluid's mean (DfsphFields::vref):
// the expansion's rounding grows with |v| |x| / (|v_i - v_j| h), which keeps it small where the
// fluid moves as one (a column falling at the start of a density solve, v* = v + g dt). The
// positions are the box's, centred at the origin.
template <class Each>
double density_rate_over(StageContext& ctx, const DfsphFields& df, const SolveRecord* rec,
                         Each&& each) {
  const PairList& pl = df.pairs;
  const std::uint32_t* js = pl.j.data();
  const float* ws = pl.w.data();
  const std::ptrdiff_t n = std::ptrdiff_t(ctx.fields.x.size());
  double total = 0;
#pragma omp parallel reduction(+ : total) if (n > kParallelAbove)
  for (auto [i, e] = pair_share(pl, n); i < e; ++i) {
    const SolveRecord& ri = rec[i];
#if defined(__AVX2__) && defined(__FMA__)
    __m256 ax = _mm256_setzero_ps(), ay = _mm256_setzero_ps(), az = _mm256_setzero_ps(),
           as = _mm256_setzero_ps();
    for (std::uint32_t k = pl.start[i]; k < pl.start[i + 1]; k += kB) {
      const Quad v = load_quad(rec, js + k, 4);  // vx, vy, vz, s
      const __m256 w = _mm256_loadu_ps(ws + k);
      ax = _mm256_fmadd_ps(w, v.a, ax);
      ay = _mm256_fmadd_ps(w, v.b, ay);
      az = _mm256_fmadd_ps(w, v.c, az);
      as = _mm256_fmadd_ps(w, v.d, as);
    }
    const float sx = lane_sum(ax), sy = lane_sum(ay), sz = lane_sum(az), ss = lane_sum(as);
#else
    float sx = 0, sy = 0, sz = 0, ss = 0;
    for (std::uint32_t k = pl.start[i]; k < pl.start[i + 1]; ++k) {
      const SolveRecord& rj = rec[js[k]];
      sx += ws[k] * rj.vx, sy += ws[k] * rj.vy, sz += ws[k] * rj.vz, ss += ws[k] * rj.s;
    }
#endif
    const float sum = ri.vx * df.gx[std::size_t(i)] + ri.vy * df.gy[std::size_t(i)] +
                      ri.vz * df.gz[std::size_t(i)] - (ri.x * sx + ri.y * sy + ri.z * sz) + ss;
    total += each(std::uint32_t(i), sum);
  }
  return total;
}

template <class Each>
double density_rate(StageContext& ctx, const DfsphFields& df, Each&& each) {
  return density_rate_over(ctx, df, df.records.data(), std::forward<Each>(each));
}

// v_i -= sum_j m (q_i + q_j) grad W_ij with q = kappa dt / rho (2017, eq. 9 with the dt taken
// into q), over fluid and ghosts (a ghost's q is its source's), into fields.v*.
// The pass itself over `records` (their q): out -= sum, or out = -sum when `assign`.
void correct_pass(const PairList& pl, const SolveRecord* rec, std::ptrdiff_t n, float* out_x,
                  float* out_y, float* out_z, bool assign) {
  const std::uint32_t* js = pl.j.data();
  const float* ws = pl.w.data();
#pragma omp parallel if (n > kParallelAbove)
  for (auto [i, e] = pair_share(pl, n); i < e; ++i) {
    const SolveRecord& ri = rec[i];
#if defined(__AVX2__) && defined(__FMA__)
    const __m256 xi = _mm256_set1_ps(ri.x), yi = _mm256_set1_ps(ri.y), zi = _mm256_set1_ps(ri.z);
    const __m256 qi = _mm256_set1_ps(ri.q);
    __m256 ax = _mm256_setzero_ps(), ay = _mm256_setzero_ps(), az = _mm256_setzero_ps();
    for (std::uint32_t k = pl.start[i]; k < pl.start[i + 1]; k += kB) {
      const Quad p = load_quad(rec, js + k, 0);  // x, y, z, q
      const __m256 w = _mm256_mul_ps(_mm256_loadu_ps(ws + k), _mm256_add_ps(qi, p.d));
      ax = _mm256_fmadd_ps(w, _mm256_sub_ps(xi, p.a), ax);
      ay = _mm256_fmadd_ps(w, _mm256_sub_ps(yi, p.b), ay);
      az = _mm256_fmadd_ps(w, _mm256_sub_ps(zi, p.c), az);
    }
    const float sx = lane_sum(ax), sy = lane_sum(ay), sz = lane_sum(az);
#else
    float sx = 0, sy = 0, sz = 0;
    for (std::uint32_t k = pl.start[i]; k < pl.start[i + 1]; ++k) {
      const SolveRecord& rj = rec[js[k]];
      const float w = ws[k] * (ri.q + rj.q);
      sx += w * (ri.x - rj.x), sy += w * (ri.y - rj.y), sz += w * (ri.z - rj.z);
    }
#endif
    if (assign) {
      out_x[i] = -sx, out_y[i] = -sy, out_z[i] = -sz;
    } else {
      out_x[i] -= sx, out_y[i] -= sy, out_z[i] -= sz;
    }
  }
}

void correct_velocities(StageContext& ctx, const DfsphFields& df) {
  FluidFields& f = ctx.fields;
  correct_pass(df.pairs, df.records.data(), std::ptrdiff_t(f.x.size()), f.vx.data(), f.vy.data(),
               f.vz.data(), false);
}

void spread_q_to_ghosts(StageContext& ctx, DfsphFields& df) {
  const WallGhosts& gh = ctx.ghosts;
  const std::size_t fluid = ctx.fields.x.size();
  const std::ptrdiff_t n = std::ptrdiff_t(gh.size());
#pragma omp parallel for schedule(static) if (n > kParallelAbove)
  for (std::ptrdiff_t k = 0; k < n; ++k) {
    const std::uint32_t source = gh.source[k];
    if (!(source & WallGhosts::kBodyEntry)) {
      df.q[fluid + std::size_t(k)] = df.q[source];
      continue;
    }
    // A body's boundary particle: its fluid neighbours' average (bodies.h).
    float q = 0;
    for (std::uint32_t u = gh.body_start[k]; u < gh.body_start[k + 1]; ++u)
      q += gh.body_weight[u] * df.q[gh.body_fluid[u]];
    df.q[fluid + std::size_t(k)] = q;
  }
  q_to_records(df);
}

// After a velocity correction: the ghosts' images of the new velocities (free slip: the solves'
// constraint), and the velocities over the index space.
void refresh_images(StageContext& ctx, DfsphFields& df) {
  ctx.ghosts.refresh_velocities(ctx.fields, ctx.box, 1.0f);
  unify_velocities(ctx, df);
}

void velocities_to_fields(StageContext& ctx, DfsphFields& df) {
  const Particles& ps = ctx.particles;
  FluidFields& f = ctx.fields;
  const std::ptrdiff_t n = std::ptrdiff_t(ps.size());
  double ux = 0, uy = 0, uz = 0;
#pragma omp parallel for schedule(static) reduction(+ : ux, uy, uz) if (n > kParallelAbove)
  for (std::ptrdiff_t i = 0; i < n; ++i) {
    f.vx[i] = ps.velocity[i].x();
    f.vy[i] = ps.velocity[i].y();
    f.vz[i] = ps.velocity[i].z();
    ux += f.vx[i], uy += f.vy[i], uz += f.vz[i];
  }
  // The solve's reference velocity: the fluid's mean (SolveRecord, density_rate_over).
  const double inv = n > 0 ? 1.0 / double(n) : 0.0;
  df.vref = {float(ux * inv), float(uy * inv), float(uz * inv)};
  refresh_images(ctx, df);
}

void fields_to_velocities(StageContext& ctx) {
  Particles& ps = ctx.particles;
  const FluidFields& f = ctx.fields;
  const std::ptrdiff_t n = std::ptrdiff_t(ps.size());
#pragma omp parallel for schedule(static) if (n > kParallelAbove)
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
  if (warm < 0) {
    // Continuing a solve: kappa is already in the velocities.
  } else if (warm_start) {
    // 2017, Sect. 4.3: the last step's kappa as the first correction.
    bool any = false;
#pragma omp parallel for schedule(static) reduction(|| : any) if (n > kParallelAbove)
    for (std::ptrdiff_t i = 0; i < n; ++i) {
      kappa[i] *= warm;
      df.q[i] = kappa[i] * fdt;
      any = any || df.q[i] != 0;
    }
    if (any) {
      spread_q_to_ghosts(ctx, df);
      correct_velocities(ctx, df);
      refresh_images(ctx, df);
    }
  } else {
    std::fill(kappa.begin(), kappa.end(), 0.0f);
  }
  float omega = kRelaxation;
  double last_error = std::numeric_limits<double>::infinity();
  for (;;) {
    const double sum = density_rate(ctx, df, [&](std::uint32_t i, float rate) {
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
    // In the shares of the records (fluid_share: the pair list is built).
#pragma omp parallel if (n > kParallelAbove)
    for (auto [i, e] = fluid_share(df.pairs, n); i < e; ++i) {
      const float q = omega * df.source[i] * df.alpha[i] * q_scale * ctx.fields.inv_density[i];
      const float next = std::max(kappa[i] + q / fdt, 0.0f);
      df.q[i] = (next - kappa[i]) * fdt;
      kappa[i] = next;
    }
    spread_q_to_ghosts(ctx, df);
    correct_velocities(ctx, df);
    refresh_images(ctx, df);
    ++result.iterations;
  }
  return result;
}

// The density solve by conjugate gradients (dfsph_solver.h: SolveMethod::conjugate_gradients;
// measured, not the default: it spiked the Martin & Moyce dam break's impact on the far wall to
// 1.70 rho0, README "A second pressure solver"). The first
// kJacobiFirst corrections are the projected Jacobi iteration's (iterate, warm start included):
// most solves end within them (a drop, the fluid at rest). The rest by conjugate gradients,
// preconditioned by the Jacobi step's inverse diagonal alpha_i q_scale / rho_i. The system:
// applying a correction q (every particle's, its images carrying their source's) changes the
// sources by -A q, and A is symmetric and positive semi-definite: the velocity update is the
// transpose of the rate's pair sum (dv_i = -sum_j (q_i + q_j) m grad W_ij against D rho_i/Dt =
// sum_j (v_i - v_j) . m grad W_ij), and the mirror images keep it so. A run solves A q = source on
// the particles where the constraint acts when it starts (compressed, or already pushing); each
// step builds the search direction's velocity change and its sources' change on records of its
// own (an image's change is its source's mirrored, a body's boundary particle's none), two pair
// passes a step as the Jacobi step's. A run ends when its error stops falling; the stiffness that
// came out negative is then taken back (a liquid pushes, never pulls), and a new run starts on
// the new set, also when a particle outside the run's set was squeezed beyond kSpike times the
// tolerance (without that check the still column's largest compression was 0.65-1.0%, with it
// 0.10-0.25%). After kCgRuns runs the Jacobi iteration finishes. Measured (docs/performance.md,
// "DFSPH: what did not help"): the flowing dam break at 20k, 10.3 corrections a sub-step against
// 18.7; a 6 x 24 x 6 column's first step, 118 against 565 or 232 (tests/sim:
// Dfsph.ConjugateGradientsNeedFewerCorrectionsThanJacobiOnADeepColumn).
constexpr int kCgRuns = 3;
constexpr int kJacobiFirst = 4;
constexpr double kSpike = 5;
template <class Measure>
SolveResult iterate_cg(StageContext& ctx, DfsphFields& df, std::vector<float>& kappa, double dt,
                       float warm, float q_scale, double error_scale, double tol,
                       int max_iterations, bool warm_start, Measure&& measure) {
  Particles& ps = ctx.particles;
  FluidFields& f = ctx.fields;
  const std::ptrdiff_t n = std::ptrdiff_t(ps.size());
  const std::ptrdiff_t ghosts = std::ptrdiff_t(ctx.ghosts.size());
  const float fdt = float(dt);
  if (n == 0) return {};
  const bool par = n > kParallelAbove;
  const auto apply = [&](auto&& q_of) {
    bool any = false;
#pragma omp parallel for schedule(static) reduction(|| : any) if (par)
    for (std::ptrdiff_t i = 0; i < n; ++i) {
      df.q[i] = q_of(i);
      any = any || df.q[i] != 0;
    }
    if (!any) return;
    spread_q_to_ghosts(ctx, df);
    correct_velocities(ctx, df);
    refresh_images(ctx, df);
  };
  // The first corrections by the Jacobi iteration: most solves end within them (a drop, the
  // fluid at rest), and conjugate gradients take over the slow ones.
  SolveResult result = iterate(ctx, df, kappa, dt, warm, q_scale, error_scale, tol,
                               std::min(kJacobiFirst, max_iterations), warm_start, measure);
  if (!result.capped) return result;
  result.capped = false;
  const std::size_t un = std::size_t(n);
  std::vector<float> src(un), lin(un), z(un), dir(un), pre(un);
  std::vector<std::uint8_t> active(un);
  for (std::ptrdiff_t i = 0; i < n; ++i) pre[i] = df.alpha[i] * q_scale * f.inv_density[i];
  const auto measure_all = [&] {
    const double sum = density_rate(ctx, df, [&](std::uint32_t i, float rate) {
      const float v = measure(i, rate);
      src[i] = v;
      return v > 0 || kappa[i] > 0 ? double(std::abs(v)) : 0.0;
    });
    return sum / double(n) * error_scale;
  };
  const WallGhosts& gh = ctx.ghosts;
  const bool rotated = ctx.box.rotated();
  const Eigen::Matrix3f world_from_box = ctx.box.orientation.toRotationMatrix();
  const Eigen::Matrix3f box_from_world = world_from_box.transpose();
  std::vector<SolveRecord> drec(df.records);  // positions; q and velocities per direction
  std::vector<float> dvx(un), dvy(un), dvz(un);
  result.error = measure_all();
  int runs = 0;
  // Particles outside a run's active set can be squeezed while it runs (they were expanding when
  // it started): a compression beyond kSpike times the tolerance starts another run with them.
  const auto spike = [&] {
    bool any = false;
    for (std::ptrdiff_t i = 0; i < n && !any; ++i)
      any = !active[i] && double(src[i]) * error_scale > kSpike * tol;
    return any;
  };
  std::fill(active.begin(), active.end(), std::uint8_t(1));
  while ((result.error > tol || spike()) && result.iterations < max_iterations &&
         runs++ < kCgRuns) {
    double rz = 0;
    for (std::ptrdiff_t i = 0; i < n; ++i) {
      active[i] = src[i] > 0 || kappa[i] > 0;
      z[i] = active[i] ? pre[i] * src[i] : 0.0f;
      dir[i] = z[i];
      rz += active[i] ? double(src[i]) * z[i] : 0.0;
    }
    bool stalled = false;
    // A run ends when its error stops falling (by 2% over three iterations): the system it
    // solves is converged, and what is left are particles outside its active set.
    std::array<double, 3> recent{};
    recent.fill(std::numeric_limits<double>::infinity());
    int in_run = 0;
    for (int first = 1; (first || result.error > tol) && result.iterations < max_iterations;
         first = 0) {
      // The velocity change of the correction dir, dv = -sum_j (dir_i + dir_j) m grad W_ij, and
      // the change of the sources it makes, on the direction's own records (its q and dv; an
      // image's dv is its source's mirrored, a body's boundary particle's 0): the velocities
      // themselves change once, by a dv.
#pragma omp parallel for schedule(static) if (par)
      for (std::ptrdiff_t i = 0; i < n; ++i) drec[i].q = dir[i];
#pragma omp parallel for schedule(static) if (ghosts > kParallelAbove)
      for (std::ptrdiff_t k = 0; k < ghosts; ++k) {
        const std::uint32_t source = gh.source[k];
        float q = 0;
        if (!(source & WallGhosts::kBodyEntry)) {
          q = dir[source];
        } else {
          for (std::uint32_t u = gh.body_start[k]; u < gh.body_start[k + 1]; ++u)
            q += gh.body_weight[u] * dir[gh.body_fluid[u]];
        }
        drec[n + k].q = q;
      }
      correct_pass(df.pairs, drec.data(), n, dvx.data(), dvy.data(), dvz.data(), true);
#pragma omp parallel for schedule(static) if (par)
      for (std::ptrdiff_t i = 0; i < n; ++i) set_velocity(drec[i], dvx[i], dvy[i], dvz[i]);
#pragma omp parallel for schedule(static) if (ghosts > kParallelAbove)
      for (std::ptrdiff_t k = 0; k < ghosts; ++k) {
        const std::uint32_t source = gh.source[k];
        SolveRecord& g = drec[n + k];
        if (source & WallGhosts::kBodyEntry) {
          set_velocity(g, 0, 0, 0);
          continue;
        }
        Eigen::Vector3f v(dvx[source], dvy[source], dvz[source]);
        if (rotated) v = box_from_world * v;
        for (int a = 0; a < 3; ++a)
          if ((gh.flips[k] >> a) & 1u) v[a] = -v[a];
        if (rotated) v = world_from_box * v;
        set_velocity(g, v.x(), v.y(), v.z());
      }
      density_rate_over(ctx, df, drec.data(), [&](std::uint32_t i, float rate) {
        lin[i] = measure(i, rate) - measure(i, 0.0f);
        return 0.0;
      });
      double pap = 0;
#pragma omp parallel for schedule(static) reduction(+ : pap) if (par)
      for (std::ptrdiff_t i = 0; i < n; ++i)
        if (active[i]) pap -= double(dir[i]) * lin[i];
      ++result.iterations;
      const float a = pap > 0 ? float(rz / pap) : 0.0f;
      if (!(pap > 0)) stalled = true;
      double err = 0, rz_next = 0;
#pragma omp parallel for schedule(static) reduction(+ : err, rz_next) if (par)
      for (std::ptrdiff_t i = 0; i < n; ++i) {
        f.vx[i] += a * dvx[i];
        f.vy[i] += a * dvy[i];
        f.vz[i] += a * dvz[i];
        src[i] += a * lin[i];
        kappa[i] += a * dir[i] / fdt;
        if (src[i] > 0 || kappa[i] > 0) err += std::abs(src[i]);
        z[i] = active[i] ? pre[i] * src[i] : 0.0f;
        rz_next += active[i] ? double(src[i]) * z[i] : 0.0;
      }
      result.error = err / double(n) * error_scale;
      if (stalled) break;
      if (result.error > 0.98 * recent[std::size_t(in_run % 3)]) break;
      recent[std::size_t(in_run++ % 3)] = result.error;
      const float beta = rz > 0 ? float(rz_next / rz) : 0.0f;
      rz = rz_next;
#pragma omp parallel for schedule(static) if (par)
      for (std::ptrdiff_t i = 0; i < n; ++i) dir[i] = z[i] + beta * dir[i];
    }
    // The pressure pushes, never pulls: a negative stiffness is taken back, and the run starts
    // again on the new active set.
    refresh_images(ctx, df);  // the records' velocities, for the next measure
    bool clamped = false;
    for (std::ptrdiff_t i = 0; i < n; ++i) clamped = clamped || kappa[i] < 0;
    if (clamped) {
      apply([&](std::ptrdiff_t i) {
        const float back = kappa[i] < 0 ? -kappa[i] * fdt : 0.0f;
        if (kappa[i] < 0) kappa[i] = 0;
        return back;
      });
      result.error = measure_all();
    } else {
      result.error = measure_all();
      if (stalled) break;
    }
  }
  if (result.error > tol && result.iterations < max_iterations) {
    // The active set still moves (particles leave and join the compressed region as the
    // stiffness is taken back): the projected Jacobi iteration finishes the solve from here.
    SolveResult rest = iterate(ctx, df, kappa, dt, -1.0f, q_scale, error_scale, tol,
                               max_iterations - result.iterations, true, measure);
    result.iterations += rest.iterations;
    result.error = rest.error;
  }
  result.capped = result.error > tol;
  return result;
}

}  // namespace

namespace {

// The density sum of compute_density; kMasses: some neighbours have another mass than the
// fluid's (DfsphFields::mass), else every neighbour is m.
template <bool kMasses>
void density_sums(StageContext& ctx, const CubicSplineKernel& w, DfsphFields& df) {
  const NeighbourList& lists = *ctx.neighbours;
  Particles& ps = ctx.particles;
  FluidFields& f = ctx.fields;
  const std::ptrdiff_t n = std::ptrdiff_t(ps.size());
  const float h2 = w.h2, inv_h = w.inv_h;
  const float scale = ctx.mass * w.value_coef;
  [[maybe_unused]] const SolveRecord* rec = df.records.data();
  [[maybe_unused]] const float* mass = df.mass.data();
  // In the shares of the candidate pass that wrote the lists (candidates.h: particle_share).
#pragma omp parallel if (n > kParallelAbove)
  for (auto [i, e] = particle_share(ctx.grid); i < e; ++i) {
    const std::uint32_t* js = lists.padded(std::uint32_t(i));
    const std::uint32_t count = lists.padded_count(std::uint32_t(i));
    const float xi = f.x[i], yi = f.y[i], zi = f.z[i];
#if defined(__AVX2__) && defined(__FMA__)
    // The same sum by 8 records at a time (load_quad), as the solves' passes read them.
    const __m256 X = _mm256_set1_ps(xi), Y = _mm256_set1_ps(yi), Z = _mm256_set1_ps(zi);
    const __m256 H2 = _mm256_set1_ps(h2), IH = _mm256_set1_ps(inv_h);
    const __m256 one = _mm256_set1_ps(1), half = _mm256_set1_ps(0.5f);
    __m256 acc = _mm256_setzero_ps();
    for (std::uint32_t k = 0; k < count; k += kB) {
      const Quad p = load_quad(rec, js + k, 0);
      const __m256 dx = _mm256_sub_ps(X, p.a), dy = _mm256_sub_ps(Y, p.b),
                   dz = _mm256_sub_ps(Z, p.c);
      const __m256 r2 = _mm256_fmadd_ps(dz, dz, _mm256_fmadd_ps(dy, dy, _mm256_mul_ps(dx, dx)));
      const __m256 q = _mm256_mul_ps(_mm256_sqrt_ps(r2), IH), t = _mm256_sub_ps(one, q);
      // 6 q^2 (q - 1) + 1 inside q <= 1/2, 2 (1 - q)^3 beyond.
      const __m256 inner = _mm256_fmadd_ps(_mm256_mul_ps(_mm256_set1_ps(6), _mm256_mul_ps(q, q)),
                                           _mm256_sub_ps(q, one), one);
      const __m256 outer = _mm256_mul_ps(_mm256_set1_ps(2), _mm256_mul_ps(t, _mm256_mul_ps(t, t)));
      __m256 wq = _mm256_and_ps(_mm256_blendv_ps(outer, inner, _mm256_cmp_ps(q, half, _CMP_LE_OQ)),
                                _mm256_cmp_ps(r2, H2, _CMP_LT_OQ));
      if constexpr (kMasses)
        wq = _mm256_mul_ps(
            wq, _mm256_i32gather_ps(
                    mass, _mm256_loadu_si256(reinterpret_cast<const __m256i*>(js + k)), 4));
      acc = _mm256_add_ps(acc, wq);
    }
    const float sum = lane_sum(acc);
#else
    float sum = 0;
#pragma omp simd reduction(+ : sum)
    for (std::uint32_t k = 0; k < count; ++k) {
      const std::uint32_t j = js[k];
      const float dx = xi - rec[j].x, dy = yi - rec[j].y, dz = zi - rec[j].z;
      const float r2 = dx * dx + dy * dy + dz * dz;
      const float q = std::sqrt(r2) * inv_h, t = 1 - q;
      const float wq = q <= 0.5f ? 6 * q * q * (q - 1) + 1 : 2 * t * t * t;
      sum += r2 < h2 ? (kMasses ? mass[j] : 1.0f) * wq : 0.0f;
    }
#endif
    const float rho = scale * sum;  // > 0: the particle itself always counts
    ps.density[i] = rho;
    f.inv_density[i] = 1.0f / rho;
    f.pressure_density[i] = 0;
  }
}

}  // namespace

void compute_density(StageContext& ctx, const CubicSplineKernel& w, DfsphFields& df) {
  if (ctx.neighbours == nullptr)
    throw std::logic_error("dfsph compute_density: the StageContext has no NeighbourList");
  if (!ctx.neighbours->current()) build_neighbour_lists(ctx);
  const Particles& ps = ctx.particles;
  const FluidFields& f = ctx.fields;
  const WallGhosts& gh = ctx.ghosts;
  const FluidFields& g = gh.fields;
  const std::ptrdiff_t n = std::ptrdiff_t(ps.size());
  const std::ptrdiff_t ghosts = std::ptrdiff_t(gh.size());
  const bool masses = !gh.body_masses.empty();
  // The solves' records over the lists' index space: positions now, velocities and q as the
  // solves go; the dummy far from every particle (the padding drops out by r < h like any pair
  // beyond h), at rest, with q = 0. The masses beside them, with bodies only.
  df.records.resize(std::size_t(n + ghosts + 1));
  if (masses)
    df.mass.assign(std::size_t(n + ghosts + 1), 1.0f);
  else
    df.mass.clear();
#pragma omp parallel for schedule(static) if (n > kParallelAbove)
  for (std::ptrdiff_t k = 0; k < n + ghosts; ++k) {
    const bool fluid = k < n;
    const std::size_t j = std::size_t(fluid ? k : k - n);
    SolveRecord& r = df.records[std::size_t(k)];
    r = SolveRecord{};
    r.x = fluid ? f.x[j] : g.x[j], r.y = fluid ? f.y[j] : g.y[j], r.z = fluid ? f.z[j] : g.z[j];
    if (masses && !fluid && (gh.source[j] & WallGhosts::kBodyEntry))
      df.mass[std::size_t(k)] = gh.body_masses[gh.source[j] & ~WallGhosts::kBodyEntry];
  }
  df.records.back() = SolveRecord{};
  df.records.back().x = df.records.back().y = df.records.back().z = kFarAway;
  if (masses)
    density_sums<true>(ctx, w, df);
  else
    density_sums<false>(ctx, w, df);
  ctx.ghosts.copy_from_sources(ctx.fields);
}

void compute_alpha(StageContext& ctx, DfsphFields& df) {
  Particles& ps = ctx.particles;
  const FluidFields& f = ctx.fields;
  const std::size_t n = ps.size(), ghosts = ctx.ghosts.size();
  if (ctx.neighbours == nullptr || !ctx.neighbours->current() ||
      df.records.size() != n + ghosts + 1)
    throw std::logic_error(
        "compute_alpha: needs the sub-step's lists and positions (compute_density)");
  const NeighbourList& lists = *ctx.neighbours;
  df.resize(n);
  df.q.assign(n + ghosts + 1, 0.0f);
  velocities_to_fields(ctx, df);
  const float G = ctx.mass * ctx.kernels.cubic.gradient_coef;
  const float h2 = ctx.kernels.cubic.h2, inv_h = ctx.kernels.cubic.inv_h;
  const double ratio = ctx.params.support_ratio;
  const float sparse_below =
      float(kSparseFraction * 4.0 / 3.0 * std::numbers::pi * ratio * ratio * ratio);
  PairList& pl = df.pairs;
  pl.start.resize(n + 1);
  pl.start[0] = 0;
  for (std::size_t i = 0; i < n; ++i)
    pl.start[i + 1] = pl.start[i] + lists.padded_count(std::uint32_t(i));
  const std::size_t pairs = pl.start[n];
  pl.w.resize(pairs);
  pl.j.resize(pairs);
  [[maybe_unused]] const SolveRecord* rec = df.records.data();
  const std::ptrdiff_t sn = std::ptrdiff_t(n);
  // kMasses: some neighbours have another mass than the fluid's (DfsphFields::mass), taken into
  // w_ij; else every neighbour is m.
  [[maybe_unused]] const float* mass = df.mass.data();
  const auto pass = [&]<bool kMasses>() {
  // In the shares of the candidate pass that wrote the lists (candidates.h: particle_share).
#pragma omp parallel if (sn > kParallelAbove)
    for (auto [ii, e] = particle_share(ctx.grid); ii < e; ++ii) {
      const std::uint32_t i = std::uint32_t(ii);
      const std::uint32_t* js = lists.padded(i);
      const std::uint32_t padded = lists.padded_count(i);
      const std::uint32_t base = pl.start[i];
      std::uint32_t* out_j = pl.j.data() + base;
      float* out_w = pl.w.data() + base;
      const float xi = f.x[i], yi = f.y[i], zi = f.z[i];
#if defined(__AVX2__) && defined(__FMA__)
      const __m256 X = _mm256_set1_ps(xi), Y = _mm256_set1_ps(yi), Z = _mm256_set1_ps(zi);
      const __m256 H2 = _mm256_set1_ps(h2), IH = _mm256_set1_ps(inv_h), GG = _mm256_set1_ps(G);
      const __m256 one = _mm256_set1_ps(1), half = _mm256_set1_ps(0.5f);
      const __m256i self = _mm256_set1_epi32(int(i));
      __m256 ax = _mm256_setzero_ps(), ay = _mm256_setzero_ps(), az = _mm256_setzero_ps(),
             aq = _mm256_setzero_ps();
      for (std::uint32_t k = 0; k < padded; k += kB) {
        const __m256i jv = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(js + k));
        _mm256_storeu_si256(reinterpret_cast<__m256i*>(out_j + k), jv);
        const Quad p = load_quad(rec, js + k, 0);
        const __m256 dx = _mm256_sub_ps(X, p.a), dy = _mm256_sub_ps(Y, p.b),
                     dz = _mm256_sub_ps(Z, p.c);
        const __m256 r2 = _mm256_fmadd_ps(dz, dz, _mm256_fmadd_ps(dy, dy, _mm256_mul_ps(dx, dx)));
        const __m256 r = _mm256_sqrt_ps(r2), q = _mm256_mul_ps(r, IH), t = _mm256_sub_ps(one, q);
        // slope (kernels.h: CubicSplineKernel::slope): (3q - 2)/h inside q <= 1/2, -(1 - q)^2 / r
        // beyond; 0 beyond h (the padding) and for the particle itself.
        const __m256 inner =
            _mm256_mul_ps(_mm256_fmsub_ps(_mm256_set1_ps(3), q, _mm256_set1_ps(2)), IH);
        const __m256 outer = _mm256_div_ps(_mm256_sub_ps(_mm256_setzero_ps(), _mm256_mul_ps(t, t)),
                                           _mm256_max_ps(r, _mm256_set1_ps(1e-30f)));
        const __m256 slope = _mm256_blendv_ps(outer, inner, _mm256_cmp_ps(q, half, _CMP_LE_OQ));
        const __m256 keep = _mm256_andnot_ps(_mm256_castsi256_ps(_mm256_cmpeq_epi32(jv, self)),
                                             _mm256_cmp_ps(r2, H2, _CMP_LT_OQ));
        __m256 w = _mm256_and_ps(_mm256_mul_ps(GG, slope), keep);
        if constexpr (kMasses) w = _mm256_mul_ps(w, _mm256_i32gather_ps(mass, jv, 4));
        _mm256_storeu_ps(out_w + k, w);
        ax = _mm256_fmadd_ps(w, dx, ax);
        ay = _mm256_fmadd_ps(w, dy, ay);
        az = _mm256_fmadd_ps(w, dz, az);
        aq = _mm256_fmadd_ps(_mm256_mul_ps(w, w), r2, aq);
      }
      const float sx = lane_sum(ax), sy = lane_sum(ay), sz = lane_sum(az), sq = lane_sum(aq);
#else
      float sx = 0, sy = 0, sz = 0, sq = 0;
#pragma omp simd reduction(+ : sx, sy, sz, sq)
      for (std::uint32_t k = 0; k < padded; ++k) {
        const std::uint32_t j = js[k];
        const float dx = xi - rec[j].x, dy = yi - rec[j].y, dz = zi - rec[j].z;
        const float r2 = dx * dx + dy * dy + dz * dz;
        // m_j grad W_ij = (m_j / m) G slope(r^2) d (kernels.h: CubicSplineKernel::slope), 0 beyond
        // h (the padding) and for the particle itself.
        const float r = std::sqrt(r2), q = r * inv_h, t = 1 - q;
        const float slope = q <= 0.5f ? (3 * q - 2) * inv_h : -t * t / std::max(r, 1e-30f);
        const float w = r2 < h2 && j != i ? G * slope * (kMasses ? mass[j] : 1.0f) : 0.0f;
        const float gx = w * dx, gy = w * dy, gz = w * dz;
        out_j[k] = j;
        out_w[k] = w;
        sx += gx, sy += gy, sz += gz;
        sq += gx * gx + gy * gy + gz * gz;
      }
#endif
      // 2015, eq. 11: the i-th row's diagonal of the Jacobi step.
      const float denominator = sx * sx + sy * sy + sz * sz + sq;
      df.gx[i] = sx, df.gy[i] = sy, df.gz[i] = sz;
      const std::uint32_t count = std::uint32_t(lists.of(i).size());  // itself included
      df.alpha[i] = count > 1 && denominator > 0 ? ps.density[i] / denominator : 0.0f;
      df.sparse[i] = float(count) < sparse_below ? 1 : 0;
    }
  };
  if (ctx.ghosts.body_masses.empty())
    pass.template operator()<false>();
  else
    pass.template operator()<true>();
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
                          int max_iterations, bool warm, SolveMethod method) {
  Particles& ps = ctx.particles;
  velocities_to_fields(ctx, df);
  // The bodies' boundary particles: the hydrostatic part of their stiffness (wall_ghosts.h:
  // body_hydrostatic), once, as a correction of its own before the solve.
  if (const std::vector<float>& extra = ctx.ghosts.body_hydrostatic; !extra.empty()) {
    const std::size_t n = ps.size();
    std::fill(df.q.begin(), df.q.end(), 0.0f);
    bool any = false;
    for (std::size_t k = 0; k < extra.size(); ++k) {
      df.q[n + k] = extra[k] * float(dt);
      any = any || extra[k] != 0;
    }
    if (any) {
      q_to_records(df);
      correct_velocities(ctx, df);
      refresh_images(ctx, df);
    }
  }
  // kappa_i = (rho*_i - rho0) alpha_i / dt^2 (2015, eq. 12 of the 2017 paper's Algorithm 3), so
  // q = kappa dt / rho = source alpha / (dt rho): q_scale 1/dt. Error: mean (rho* - rho0)/rho0.
  const float rho0 = float(ctx.params.rest_density);
  const float fdt = float(dt);
  const auto src = [&](std::uint32_t i, float rate) { return ps.density[i] + fdt * rate - rho0; };
  SolveResult r = method == SolveMethod::conjugate_gradients
                      ? iterate_cg(ctx, df, ps.dfsph_density_kappa, dt, kWarmDensity, 1.0f / fdt,
                                   1.0 / rho0, tol, max_iterations, warm, src)
                      : iterate(ctx, df, ps.dfsph_density_kappa, dt, kWarmDensity, 1.0f / fdt,
                                1.0 / rho0, tol, max_iterations, warm, src);
  fields_to_velocities(ctx);
  // p_i = kappa_i rho_i with kappa_i = (kappa/rho)_i rho_i, the stiffness both solves applied
  // (dfsph_solver.h).
  const std::ptrdiff_t n = std::ptrdiff_t(ps.size());
#pragma omp parallel for schedule(static) if (n > kParallelAbove)
  for (std::ptrdiff_t i = 0; i < n; ++i)
    ps.pressure[i] =
        (ps.dfsph_density_kappa[i] + ps.dfsph_divergence_kappa[i]) * ps.density[i] * ps.density[i];
  return r;
}

}  // namespace sph
