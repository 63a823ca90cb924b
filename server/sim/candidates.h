// The gather step of every pair loop: the candidates of a cell's 27 neighbour cells are copied
// into contiguous float arrays, so each particle of the cell runs one branch-free loop over them
// that the compiler vectorises (r^2 < h^2 becomes a mask, not a branch).
#pragma once

#include <omp.h>

#include <algorithm>
#include <array>
#include <cstring>
#include <span>
#include <vector>

#include "neighbour_grid.h"

namespace sph {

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

class CandidateBuffer {
 public:
  static constexpr int kMaxFields = 8;

  // Copies the given source arrays over the neighbour ranges of cell c, first of the fluid (on
  // grid's own cells), then of the wall ghosts (binned on the same cells by ghost_starts);
  // field(k) then holds source k's values for all size() candidates.
  template <std::size_t N>
  void gather(const NeighbourGrid& grid, int c, const std::array<const float*, N>& fluid,
              std::span<const std::uint32_t> ghost_starts,
              const std::array<const float*, N>& ghost) {
    static_assert(N <= kMaxFields);
    std::array<IndexRange, 9> fluid_ranges, ghost_ranges;
    const int nf = grid.neighbour_ranges(c, fluid_ranges);
    const int ng = ghost_starts.empty() ? 0 : grid.neighbour_ranges(c, ghost_starts, ghost_ranges);
    std::size_t total = 0;
    for (int r = 0; r < nf; ++r) total += fluid_ranges[r].end - fluid_ranges[r].begin;
    for (int r = 0; r < ng; ++r) total += ghost_ranges[r].end - ghost_ranges[r].begin;
    size_ = total;
    for (std::size_t k = 0; k < N; ++k) {
      if (fields_[k].size() < total) fields_[k].resize(std::max(total, 2 * fields_[k].size()));
      float* dst = fields_[k].data();
      for (int r = 0; r < nf; ++r) dst = copy(dst, fluid[k], fluid_ranges[r]);
      for (int r = 0; r < ng; ++r) dst = copy(dst, ghost[k], ghost_ranges[r]);
    }
  }
  const float* field(int k) const { return fields_[k].data(); }
  std::size_t size() const { return size_; }

 private:
  static float* copy(float* dst, const float* src, IndexRange r) {
    const std::size_t len = r.end - r.begin;
    std::memcpy(dst, src + r.begin, len * sizeof(float));
    return dst + len;
  }
  std::array<std::vector<float>, kMaxFields> fields_;
  std::size_t size_ = 0;
};

// Runs body(cell, buffer) for every non-empty cell, in parallel over cells, each thread with its
// own buffer (buffers must hold omp_get_max_threads() entries).
template <class Body>
void for_each_cell(const NeighbourGrid& grid, std::vector<CandidateBuffer>& buffers, Body&& body) {
  const int cells = grid.cell_count();
#pragma omp parallel
  {
    CandidateBuffer& buffer = buffers[std::size_t(omp_get_thread_num())];
#pragma omp for schedule(dynamic, 16)
    for (int c = 0; c < cells; ++c)
      if (grid.cell_end(c) > grid.cell_begin(c)) body(c, buffer);
  }
}

}  // namespace sph
