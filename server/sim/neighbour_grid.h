// Uniform neighbour grid (cell edge >= h) built by a parallel counting sort. The grid does not
// move particles itself: build() returns the permutation that sorts them by cell, the caller
// applies it with Particles::reorder (the one place that permutes every array), and from then on
// the particles of cell c are the contiguous index range [cell_begin(c), cell_end(c)).
// Cells are numbered x fastest, so the three cells x-1, x, x+1 of a row are one contiguous range
// and the 27 cells around a cell are 9 ranges.
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <span>
#include <vector>

namespace sph {

struct IndexRange {
  std::uint32_t begin = 0, end = 0;
};

class NeighbourGrid {
 public:
  // Bins the positions over their bounding box. Cells are at least h wide; they are widened when
  // the bounding box would need more than ~2 cells per particle (particles far apart), which
  // keeps memory bounded and costs nothing in correctness. Fills order: new[i] = old[order[i]].
  void build(std::span<const Eigen::Vector3f> positions, float h,
             std::vector<std::uint32_t>& order);

  int cell_count() const { return int(cell_start_.size()) - 1; }
  std::uint32_t cell_begin(int c) const { return cell_start_[c]; }
  std::uint32_t cell_end(int c) const { return cell_start_[c + 1]; }
  Eigen::Vector3i dims() const { return dims_; }
  float cell_size() const { return cell_size_; }
  // The positions' bounding box as build found it: its size along each axis.
  Eigen::Vector3f extent() const { return extent_; }
  Eigen::Vector3i cell_coords(int c) const {
    return {c % dims_.x(), (c / dims_.x()) % dims_.y(), c / (dims_.x() * dims_.y())};
  }

  // The (up to 9) particle ranges covering the 27 cells around c; returns how many.
  int neighbour_ranges(int c, std::array<IndexRange, 9>& out) const {
    return neighbour_ranges(c, cell_start_, out);
  }
  // The same over another point set binned on this grid (cell_of, counting_sort below), such as
  // the wall ghosts: starts holds cell_count() + 1 prefix offsets.
  int neighbour_ranges(int c, std::span<const std::uint32_t> starts,
                       std::array<IndexRange, 9>& out) const;
  // The cell holding p; points outside the grid go to the nearest edge cell (cells are >= h,
  // so a point less than h outside still meets all its neighbours in the 27 cells around).
  std::uint32_t cell_of(const Eigen::Vector3f& p) const;

 private:
  Eigen::Vector3f origin_{0, 0, 0}, extent_{0, 0, 0};
  Eigen::Vector3i dims_{1, 1, 1};
  float cell_size_ = 1, inv_cell_size_ = 1;
  std::vector<std::uint32_t> cell_start_{0, 0};  // cell_count() + 1 prefix offsets
  std::vector<std::uint32_t> cell_of_;           // per particle, input order
  std::vector<std::uint32_t> thread_offsets_;    // threads x cells, for the parallel scatter
};

}  // namespace sph
