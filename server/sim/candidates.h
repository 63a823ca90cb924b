// The gather step of every pair loop: the candidates of a cell's 27 neighbour cells are copied
// into contiguous float arrays, so each particle of the cell runs one branch-free loop over them
// that the compiler vectorises (r^2 < h^2 becomes a mask, not a branch).
#pragma once

#include <omp.h>

#include <algorithm>
#include <array>
#include <cstddef>
#include <cstring>
#include <span>
#include <utility>
#include <vector>

#include "neighbour_grid.h"

#if defined(__AVX512F__)
#include <immintrin.h>
#endif

namespace sph {

// dst[0, len) = src[0, len), and index[0, len) = first, first + 1, ...: a cell range's copy into
// the candidate buffers. A range is a row of up to three cells (about 24 particles at h = 2 d),
// for which a call to memcpy costs more than the copy (perf: 7% of a Müller sub-step at 50k);
// with AVX-512, whole and masked 16-lane moves.
inline void copy_range(float* x, float* y, float* z, std::uint32_t* index, const float* sx,
                       const float* sy, const float* sz, std::uint32_t first, std::uint32_t len) {
#if defined(__AVX512F__)
  const __m512i lanes = _mm512_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15);
  for (std::uint32_t q = 0; q < len; q += 16) {
    const std::uint32_t left = len - q;
    const __mmask16 m = left >= 16 ? __mmask16(0xFFFF) : __mmask16((1u << left) - 1);
    _mm512_mask_storeu_ps(x + q, m, _mm512_maskz_loadu_ps(m, sx + q));
    _mm512_mask_storeu_ps(y + q, m, _mm512_maskz_loadu_ps(m, sy + q));
    _mm512_mask_storeu_ps(z + q, m, _mm512_maskz_loadu_ps(m, sz + q));
    _mm512_mask_storeu_epi32(index + q, m,
                             _mm512_add_epi32(_mm512_set1_epi32(int(first + q)), lanes));
  }
#else
  std::memcpy(x, sx, len * sizeof(float));
  std::memcpy(y, sy, len * sizeof(float));
  std::memcpy(z, sz, len * sizeof(float));
  for (std::uint32_t q = 0; q < len; ++q) index[q] = first + q;
#endif
}

// Particle attributes as separate float arrays in grid order, the sources of the gathers.
struct FluidFields {
  std::vector<float> x, y, z;           // m
  std::vector<float> vx, vy, vz;        // m/s
  std::vector<float> inv_density;       // 1/rho, m^3/kg
  std::vector<float> pressure_density;  // p/rho, m^2/s^2
  void resize(std::size_t n) {
    for (auto* v : {&x, &y, &z, &vx, &vy, &vz, &inv_density, &pressure_density}) v->resize(n);
  }
};

// The candidates of cell c: the (up to 9) index ranges over the 27 cells around it, of the fluid
// (on grid's own cells) and of the wall ghosts (binned on the same cells by ghost_starts; empty:
// none), and how many candidates they hold.
struct CellRanges {
  std::array<IndexRange, 9> fluid, ghost;
  int fluid_count = 0, ghost_count = 0;
  std::size_t total = 0;
  CellRanges(const NeighbourGrid& grid, int c, std::span<const std::uint32_t> ghost_starts) {
    fluid_count = grid.neighbour_ranges(c, fluid);
    ghost_count = ghost_starts.empty() ? 0 : grid.neighbour_ranges(c, ghost_starts, ghost);
    for (int r = 0; r < fluid_count; ++r) total += fluid[r].end - fluid[r].begin;
    for (int r = 0; r < ghost_count; ++r) total += ghost[r].end - ghost[r].begin;
  }
};

// One source array of a gather: the fluid's values and, where wall ghosts take part, the ghosts'.
struct Column {
  const float* fluid = nullptr;
  const float* ghost = nullptr;
};

// The column `member` of the fluid and of its wall ghosts.
inline Column column(const FluidFields& fluid, const FluidFields& ghosts,
                     std::vector<float> FluidFields::*member) {
  return {(fluid.*member).data(), (ghosts.*member).data()};
}

// A gather's result: one pointer per requested column, in the order the columns were given, each
// to size() contiguous candidate values. Callers bind them by name in the same statement:
//   const auto [cx, cy, cz] = buf.gather(grid, c, ghost_starts, std::array{cx_col, cy_col,
//   cz_col});
template <std::size_t N>
using Gathered = std::array<const float*, N>;

// Aligned to a cache line so that two threads' buffers (neighbours in a vector) share none.
class alignas(64) CandidateBuffer {
 public:
  static constexpr std::size_t kMaxColumns = 8;

  // Copies the given columns over the neighbour ranges of cell c, first of the fluid (on grid's
  // own cells), then of the wall ghosts (binned on the same cells by ghost_starts; empty: none).
  template <std::size_t N>
  Gathered<N> gather(const NeighbourGrid& grid, int c, std::span<const std::uint32_t> ghost_starts,
                     const std::array<Column, N>& columns) {
    static_assert(N <= kMaxColumns);
    const CellRanges ranges(grid, c, ghost_starts);
    const auto& [fluid_ranges, ghost_ranges, nf, ng, total] = ranges;
    size_ = total;
    Gathered<N> out{};
    for (std::size_t k = 0; k < N; ++k) {
      if (columns_[k].size() < total) columns_[k].resize(std::max(total, 2 * columns_[k].size()));
      float* dst = columns_[k].data();
      for (int r = 0; r < nf; ++r) dst = copy(dst, columns[k].fluid, fluid_ranges[r]);
      for (int r = 0; r < ng; ++r) dst = copy(dst, columns[k].ghost, ghost_ranges[r]);
      out[k] = columns_[k].data();
    }
    return out;
  }
  std::size_t size() const { return size_; }

  // For the neighbour-list build (density_stage.cpp): the positions of cell c's candidates, fluid
  // then ghosts as gather() lays them out, with each candidate's index in the NeighbourList
  // index space (fluid j as j, ghost k as fluid_count + k). All four columns are padded to a
  // multiple of `block` entries with positions `far` (no particle within h of them) and index
  // pad_index; size() is then the padded count.
  struct Positions {
    const float *x, *y, *z;
    const std::uint32_t* index;
  };
  Positions gather_positions(const NeighbourGrid& grid, int c,
                             std::span<const std::uint32_t> ghost_starts, const FluidFields& fluid,
                             const FluidFields& ghosts, std::uint32_t fluid_count,
                             std::size_t block, float far, std::uint32_t pad_index) {
    const CellRanges ranges(grid, c, ghost_starts);
    const auto& [fluid_ranges, ghost_ranges, nf, ng, total] = ranges;
    const std::size_t padded = (total + block - 1) / block * block;
    for (std::size_t k = 0; k < 3; ++k)
      if (columns_[k].size() < padded) columns_[k].resize(std::max(padded, 2 * columns_[k].size()));
    if (indices_.size() < padded) indices_.resize(std::max(padded, 2 * indices_.size()));
    float *x = columns_[0].data(), *y = columns_[1].data(), *z = columns_[2].data();
    std::uint32_t* index = indices_.data();
    std::size_t at = 0;
    const auto take = [&](const FluidFields& from, IndexRange r, std::uint32_t shift) {
      const std::uint32_t len = r.end - r.begin;
      copy_range(x + at, y + at, z + at, index + at, from.x.data() + r.begin,
                 from.y.data() + r.begin, from.z.data() + r.begin, r.begin + shift, len);
      at += len;
    };
    for (int r = 0; r < nf; ++r) take(fluid, fluid_ranges[r], 0);
    for (int r = 0; r < ng; ++r) take(ghosts, ghost_ranges[r], fluid_count);
    for (; at < padded; ++at) {
      x[at] = y[at] = z[at] = far;
      index[at] = pad_index;
    }
    size_ = padded;
    return {x, y, z, index};
  }
  // Per-thread scratch of at least `count` indices (valid until the next call).
  std::uint32_t* scratch(std::size_t count) {
    if (scratch_.size() < count) scratch_.resize(std::max(count, 2 * scratch_.size()));
    return scratch_.data();
  }

 private:
  static float* copy(float* dst, const float* src, IndexRange r) {
    const std::size_t len = r.end - r.begin;
    std::memcpy(dst, src + r.begin, len * sizeof(float));
    return dst + len;
  }
  std::array<std::vector<float>, kMaxColumns> columns_;
  std::vector<std::uint32_t> indices_, scratch_;
  std::size_t size_ = 0;
};

// Thread t's share of the particles for the passes of a sub-step that follow the grid: the
// cells from the first whose particles start at or after n t / threads, so that every share is a
// whole number of cells and about n / threads particles. The candidate pass (for_each_cell)
// writes each particle's neighbour list from the thread whose share holds it, and the passes that
// read the lists (the densities, DFSPH's alpha, the forces) take the same shares: each core reads
// the lists it wrote. With cells handed out dynamically instead, those passes took 1.4-1.5 times
// their one-thread CPU time on two threads (perf, the built-in scene; docs/performance.md).
inline IndexRange cell_share(const NeighbourGrid& grid, int t, int threads) {
  const int cells = grid.cell_count();
  const std::uint64_t n = grid.cell_begin(cells);
  const auto first_cell = [&](int k) {
    if (k >= threads) return cells;
    const std::uint64_t target = n * std::uint64_t(k) / std::uint64_t(threads);
    int lo = 0, hi = cells;  // the first cell c with cell_begin(c) >= target
    while (lo < hi) {
      const int mid = (lo + hi) / 2;
      if (grid.cell_begin(mid) < target)
        lo = mid + 1;
      else
        hi = mid;
    }
    return lo;
  };
  return {std::uint32_t(first_cell(t)), std::uint32_t(first_cell(t + 1))};
}
// The calling thread's share as particle indices [first, second), for the passes over the lists
// inside a parallel region (all particles outside one or on one thread).
inline std::pair<std::ptrdiff_t, std::ptrdiff_t> particle_share(const NeighbourGrid& grid) {
  const IndexRange c = cell_share(grid, omp_get_thread_num(), omp_get_num_threads());
  return {grid.cell_begin(int(c.begin)), grid.cell_begin(int(c.end))};
}

// Runs body(cell, buffer) for every non-empty cell, in parallel over cells (each thread its
// cell_share), each thread with its own buffer (buffers must hold omp_get_max_threads() entries).
template <class Body>
void for_each_cell(const NeighbourGrid& grid, std::vector<CandidateBuffer>& buffers, Body&& body) {
#pragma omp parallel
  {
    CandidateBuffer& buffer = buffers[std::size_t(omp_get_thread_num())];
    const IndexRange share = cell_share(grid, omp_get_thread_num(), omp_get_num_threads());
    for (int c = int(share.begin); c < int(share.end); ++c)
      if (grid.cell_end(c) > grid.cell_begin(c)) body(c, buffer);
  }
}

}  // namespace sph
