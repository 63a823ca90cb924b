#include "neighbour_grid.h"

#include <omp.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "parallel.h"

namespace sph {

void NeighbourGrid::build(std::span<const Eigen::Vector3f> positions, float h,
                          std::vector<std::uint32_t>& order) {
  const std::ptrdiff_t n = std::ptrdiff_t(positions.size());
  order.resize(std::size_t(n));
  Eigen::Vector3f lo = Eigen::Vector3f::Zero(), hi = Eigen::Vector3f::Zero();
  if (n > 0) {
    float lx = positions[0].x(), ly = positions[0].y(), lz = positions[0].z();
    float hx = lx, hy = ly, hz = lz;
#pragma omp parallel for reduction(min                         \
                                   : lx, ly, lz) reduction(max \
                                                           : hx, hy, hz) if (n > kParallelAbove)
    for (std::ptrdiff_t i = 0; i < n; ++i) {
      const Eigen::Vector3f& p = positions[i];
      lx = std::min(lx, p.x()), ly = std::min(ly, p.y()), lz = std::min(lz, p.z());
      hx = std::max(hx, p.x()), hy = std::max(hy, p.y()), hz = std::max(hz, p.z());
    }
    lo = {lx, ly, lz};
    hi = {hx, hy, hz};
  }
  // Cells of edge s >= h; widen s until the grid holds at most max(4096, 2n) cells.
  const Eigen::Vector3f extent = hi - lo;
  if (!extent.allFinite())
    throw std::invalid_argument("NeighbourGrid::build: positions must be finite numbers");
  const double max_cells = std::max(4096.0, 2.0 * double(n));
  double s = std::max(double(h), 1e-30);
  auto cells_for = [&](double edge) {
    double prod = 1;
    for (int a = 0; a < 3; ++a) prod *= std::floor(double(extent[a]) / edge) + 1;
    return prod;
  };
  while (cells_for(s) > max_cells) s *= 1.25;
  cell_size_ = float(s);
  origin_ = lo;
  extent_ = extent;
  for (int a = 0; a < 3; ++a) dims_[a] = int(std::floor(double(extent[a]) / s)) + 1;
  const int cells = dims_.prod();
  inv_cell_size_ = float(1.0 / s);

  // Counting sort: each thread histograms its static share of particles, the offsets are laid
  // out cell-major then thread-minor, and each thread scatters its share. The result is stable
  // and the same for any thread count.
  const int threads = n > kParallelAbove ? omp_get_max_threads() : 1;
  cell_of_.resize(std::size_t(n));
  thread_offsets_.assign(std::size_t(threads) * cells, 0);
  cell_start_.assign(std::size_t(cells) + 1, 0);
#pragma omp parallel num_threads(threads)
  {
    const int t = omp_get_thread_num();
    const int nt = omp_get_num_threads();
    const std::ptrdiff_t b = n * t / nt, e = n * (t + 1) / nt;
    std::uint32_t* counts = thread_offsets_.data() + std::size_t(t) * cells;
    for (std::ptrdiff_t i = b; i < e; ++i) {
      const std::uint32_t c = cell_of(positions[i]);
      cell_of_[i] = c;
      ++counts[c];
    }
#pragma omp barrier
#pragma omp single
    {
      std::uint32_t running = 0;
      for (int c = 0; c < cells; ++c) {
        cell_start_[c] = running;
        for (int u = 0; u < nt; ++u) {
          std::uint32_t& slot = thread_offsets_[std::size_t(u) * cells + c];
          const std::uint32_t count = slot;
          slot = running;
          running += count;
        }
      }
      cell_start_[cells] = running;
    }
    for (std::ptrdiff_t i = b; i < e; ++i) order[counts[cell_of_[i]]++] = std::uint32_t(i);
  }
}

std::uint32_t NeighbourGrid::cell_of(const Eigen::Vector3f& p) const {
  const Eigen::Vector3f q = (p - origin_) * inv_cell_size_;
  const int cx = std::clamp(int(std::floor(q.x())), 0, dims_.x() - 1);
  const int cy = std::clamp(int(std::floor(q.y())), 0, dims_.y() - 1);
  const int cz = std::clamp(int(std::floor(q.z())), 0, dims_.z() - 1);
  return std::uint32_t((cz * dims_.y() + cy) * dims_.x() + cx);
}

int NeighbourGrid::neighbour_ranges(int c, std::span<const std::uint32_t> starts,
                                    std::array<IndexRange, 9>& out) const {
  const Eigen::Vector3i p = cell_coords(c);
  const int x0 = std::max(p.x() - 1, 0), x1 = std::min(p.x() + 1, dims_.x() - 1);
  int count = 0;
  for (int z = std::max(p.z() - 1, 0); z <= std::min(p.z() + 1, dims_.z() - 1); ++z)
    for (int y = std::max(p.y() - 1, 0); y <= std::min(p.y() + 1, dims_.y() - 1); ++y) {
      const int row = (z * dims_.y() + y) * dims_.x();
      const IndexRange r{starts[row + x0], starts[row + x1 + 1]};
      if (r.end > r.begin) out[count++] = r;
    }
  return count;
}

}  // namespace sph
