#include <omp.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <stdexcept>

#include "parallel.h"
#include "stages.h"

#if defined(__AVX512F__)
#include <immintrin.h>
#endif

namespace sph {
namespace {

// Candidates are padded to whole blocks of this many with positions kFar: every pair with a
// padding entry has r^2 ~ 3e30 (finite, far beyond h^2), so it drops out of every sum by the same
// mask as a real candidate beyond h.
constexpr std::size_t kBlock = 16;
constexpr float kFar = 1e15f;

#if defined(__AVX512F__)
// The sum of the 16 lanes, through memory (once per particle; GCC 12 warns of uninitialised values
// inside _mm512_reduce_add_ps and the shuffles it is made of).
inline float lane_sum(__m512 v) {
  alignas(64) float lanes[16];
  _mm512_store_ps(lanes, v);
  float sum = 0;
  for (const float x : lanes) sum += x;
  return sum;
}
#endif

// What the candidate pass gives of one particle.
struct DensitySums {
  float sum = 0;            // sum_j (h^2 - r^2)^3 over r < h (poly6 without its coefficient)
  std::uint32_t close = 0;  // candidates inside r* (the particle itself included)
  std::uint32_t count = 0;  // neighbours written to its list
};

// P consecutive particles i0.. of one cell against the cell's m (padded) candidates: their sums
// and, when lists is set, their neighbour lists, particle p's at lists + p * stride (stride >=
// m + kBlock: a block is stored whole, its neighbours packed to the front). Several particles per
// pass share each block's loads, and their list writes, each with its own write position, overlap
// (one particle at a time spent about 3 times the sum's cost on the writes; docs/performance.md).
template <int P, bool kLists>
void candidate_pass(const CandidateBuffer::Positions& cand, std::size_t m, const FluidFields& f,
                    std::uint32_t i0, float h2, float core2, std::uint32_t* lists,
                    std::size_t stride, DensitySums* out) {
#if defined(__AVX512F__)
  const __m512 H2 = _mm512_set1_ps(h2), C2 = _mm512_set1_ps(core2);
  __m512 xi[P], yi[P], zi[P], sum[P];
  std::uint32_t close[P], count[P];
  for (int p = 0; p < P; ++p) {
    xi[p] = _mm512_set1_ps(f.x[i0 + p]);
    yi[p] = _mm512_set1_ps(f.y[i0 + p]);
    zi[p] = _mm512_set1_ps(f.z[i0 + p]);
    sum[p] = _mm512_setzero_ps();
    close[p] = count[p] = 0;
  }
  for (std::size_t j = 0; j < m; j += kBlock) {
    const __m512 cx = _mm512_loadu_ps(cand.x + j), cy = _mm512_loadu_ps(cand.y + j),
                 cz = _mm512_loadu_ps(cand.z + j);
    for (int p = 0; p < P; ++p) {
      const __m512 dx = _mm512_sub_ps(xi[p], cx), dy = _mm512_sub_ps(yi[p], cy),
                   dz = _mm512_sub_ps(zi[p], cz);
      const __m512 r2 = _mm512_fmadd_ps(dz, dz, _mm512_fmadd_ps(dy, dy, _mm512_mul_ps(dx, dx)));
      const __mmask16 near = _mm512_cmp_ps_mask(r2, H2, _CMP_LT_OQ);
      const __m512 t = _mm512_sub_ps(H2, r2);
      sum[p] = _mm512_mask_add_ps(sum[p], near, sum[p], _mm512_mul_ps(_mm512_mul_ps(t, t), t));
      close[p] += unsigned(_mm_popcnt_u32(_mm512_cmp_ps_mask(r2, C2, _CMP_LT_OQ)));
      if constexpr (kLists) {
        const __m512i index = _mm512_loadu_si512(cand.index + j);
        _mm512_storeu_si512(lists + p * stride + count[p],
                            _mm512_maskz_compress_epi32(near, index));
        count[p] += unsigned(_mm_popcnt_u32(near));
      }
    }
  }
  for (int p = 0; p < P; ++p) out[p] = {lane_sum(sum[p]), close[p], count[p]};
#else
  for (int p = 0; p < P; ++p) {
    const std::uint32_t i = i0 + p;
    const float xi = f.x[i], yi = f.y[i], zi = f.z[i];
    const float *cx = cand.x, *cy = cand.y, *cz = cand.z;
    float sum = 0, close = 0;
#pragma omp simd reduction(+ : sum, close)
    for (std::size_t j = 0; j < m; ++j) {
      const float dx = xi - cx[j], dy = yi - cy[j], dz = zi - cz[j];
      const float r2 = dx * dx + dy * dy + dz * dz;
      const float t = h2 - r2;
      sum += r2 < h2 ? t * t * t : 0.0f;
      close += r2 < core2 ? 1.0f : 0.0f;
    }
    std::uint32_t count = 0;
    if constexpr (kLists) {
      std::uint32_t* list = lists + p * stride;
      for (std::size_t j = 0; j < m; ++j) {
        const float dx = xi - cx[j], dy = yi - cy[j], dz = zi - cz[j];
        if (dx * dx + dy * dy + dz * dz < h2) list[count++] = cand.index[j];
      }
    }
    out[p] = {sum, std::uint32_t(close), count};
  }
#endif
}

}  // namespace

void sort_by_cell(StageContext& ctx) {
  Particles& ps = ctx.particles;
  ctx.grid.build(ps.position, ctx.kernels.poly6.h, ctx.order);
  // The density pass that follows rewrites density and pressure; DFSPH's stiffness only under
  // DFSPH (Particles::Carry).
  ps.reorder(ctx.order, ctx.reorder_scratch,
             solver_of(ctx.params) == Solver::dfsph ? Particles::Carry::motion_and_dfsph
                                                    : Particles::Carry::motion);
  const std::ptrdiff_t n = std::ptrdiff_t(ps.size());
  ctx.fields.resize(ps.size());
  FluidFields& f = ctx.fields;
#pragma omp parallel for schedule(static) if (n > kParallelAbove)
  for (std::ptrdiff_t i = 0; i < n; ++i) {
    f.x[i] = ps.position[i].x();
    f.y[i] = ps.position[i].y();
    f.z[i] = ps.position[i].z();
  }
  ctx.ghosts.build(ps, ctx.box, ctx.kernels.poly6.h, ctx.grid, float(ctx.params.wall_slip));
  if (ctx.neighbours != nullptr) ctx.neighbours->invalidate();
}

namespace {

// The candidate pass over every cell: with kDensity, the density stage (compute_density); without,
// only the neighbour lists (build_neighbour_lists).
template <bool kDensity>
void candidate_cells(StageContext& ctx) {
  Particles& ps = ctx.particles;
  FluidFields& f = ctx.fields;
  const DensityKernel& w = ctx.kernels.density;
  const float scale = ctx.mass * w.value_coef;
  const float k = float(ctx.params.stiffness);
  const float rho0 = float(ctx.params.rest_density);
  const bool clamp = ctx.params.clamp_negative_pressure != 0;
  const FluidFields& g = ctx.ghosts.fields;
  const std::uint32_t n = std::uint32_t(ps.size());
  NeighbourList* lists = ctx.neighbours;
  if (lists != nullptr)
    lists->start(n, std::uint32_t(ctx.ghosts.size()), std::max(1, omp_get_max_threads()));
  const std::uint32_t pad_index = n + std::uint32_t(ctx.ghosts.size());
  for_each_cell(ctx.grid, ctx.buffers, [&](int c, CandidateBuffer& buf) {
    // The loops' constants are locals of the body (docs/performance.md: a captured reference is
    // reloaded in every lane by GCC's omp simd, as a gather).
    const DensityKernel kernel = w;
    const float h2 = kernel.h2, core2 = kernel.core2;
    const float self_correction =
        kernel.cusp(0.0f) - h2 * h2 * h2;  // the particle's own term, r = 0
    const CandidateBuffer::Positions cand =
        buf.gather_positions(ctx.grid, c, ctx.ghosts.cell_start, f, g, n, kBlock, kFar, pad_index);
    const std::size_t m = buf.size();
    const std::uint32_t begin = ctx.grid.cell_begin(c), end = ctx.grid.cell_end(c);
    NeighbourList::Writer* writer = lists ? &lists->writer(omp_get_thread_num()) : nullptr;
    constexpr int kGroup = 4;  // particles per candidate pass (the cell's last: 2, 1)
    const std::size_t stride = m + kBlock;
    std::uint32_t* scratch = writer ? buf.scratch(kGroup * stride) : nullptr;
    for (std::uint32_t i0 = begin; i0 < end;) {
      const std::uint32_t left = end - i0;
      const int group = left >= 4 ? 4 : left >= 2 ? 2 : 1;
      DensitySums sums[kGroup];
      const auto pass = [&]<int P>() {
        if (writer)
          candidate_pass<P, true>(cand, m, f, i0, h2, core2, scratch, stride, sums);
        else
          candidate_pass<P, false>(cand, m, f, i0, h2, core2, nullptr, stride, sums);
      };
      switch (group) {
        case 4:
          pass.template operator()<4>();
          break;
        case 2:
          pass.template operator()<2>();
          break;
        default:
          pass.template operator()<1>();
          break;
      }
      for (int p = 0; p < group; ++p) {
        const std::uint32_t i = i0 + std::uint32_t(p);
        if (writer) writer->append(i, scratch + p * stride, sums[p].count);
        if constexpr (!kDensity) continue;
        // Poly6 for every pair in the candidate pass; the cusp inside r* (DensityKernel) as a
        // correction afterwards. The particle itself is always inside, at a known correction;
        // other pairs that close are rare (none at rest, where the spacing is h/2 > r*), so this
        // pass with its square root runs only when the first saw one (docs/design.md, "Pair
        // loops").
        float sum = sums[p].sum;
        if (sums[p].close > 1) {  // besides the particle itself
          const float xi = f.x[i], yi = f.y[i], zi = f.z[i];
          const float *cx = cand.x, *cy = cand.y, *cz = cand.z;
          float extra = 0;
#pragma omp simd reduction(+ : extra)
          for (std::size_t j = 0; j < m; ++j) {
            const float dx = xi - cx[j], dy = yi - cy[j], dz = zi - cz[j];
            const float r2 = dx * dx + dy * dy + dz * dz;
            const float t = h2 - r2;
            extra += r2 < core2 ? kernel.cusp(std::sqrt(r2)) - t * t * t : 0.0f;
          }
          sum += extra;
        } else {
          sum += self_correction;
        }
        const float rho = scale * sum;  // > 0: the particle itself always counts
        float p_i = k * (rho - rho0);
        if (clamp && p_i < 0) p_i = 0;
        ps.density[i] = rho;
        ps.pressure[i] = p_i;
        f.inv_density[i] = 1.0f / rho;
        f.pressure_density[i] = p_i / rho;
      }
      i0 += std::uint32_t(group);
    }
  });
  if (lists != nullptr) lists->finish();
  if constexpr (kDensity) ctx.ghosts.copy_from_sources(f);
}

}  // namespace

void compute_density(StageContext& ctx) {
  candidate_cells<true>(ctx);
}

void build_neighbour_lists(StageContext& ctx) {
  if (ctx.neighbours == nullptr)
    throw std::logic_error("build_neighbour_lists: the StageContext has no NeighbourList");
  candidate_cells<false>(ctx);
}

}  // namespace sph
