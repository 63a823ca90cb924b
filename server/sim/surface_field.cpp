#include "surface_field.h"

#include <omp.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <sstream>
#include <stdexcept>

namespace sph {

namespace {

// Far beyond any useful mesh (and the int arithmetic of the block table stays safe).
constexpr int kMaxNodesPerAxis = 4096;
constexpr std::size_t kMaxBlocks = std::size_t(1) << 22;

}  // namespace

SurfaceGrid SurfaceGrid::make(const Eigen::Vector3f& box_size, float grid_spacing) {
  if (!box_size.allFinite() || (box_size.array() <= 0).any()) {
    std::ostringstream err;
    err << "surface mesh: box size " << box_size.transpose()
        << " must be a positive finite length on every axis (m)";
    throw std::invalid_argument(err.str());
  }
  if (!std::isfinite(grid_spacing) || grid_spacing <= 0) {
    std::ostringstream err;
    err << "surface mesh: grid spacing " << grid_spacing << " must be a positive length (m)";
    throw std::invalid_argument(err.str());
  }
  SurfaceGrid g;
  g.box_size = box_size;
  for (int a = 0; a < 3; ++a) {
    const double n = std::max(1.0, std::round(double(box_size[a]) / grid_spacing));
    if (n + 2 > kMaxNodesPerAxis) {
      std::ostringstream err;
      err << "surface mesh: grid spacing " << grid_spacing << " m gives " << n
          << " cells across a box edge of " << box_size[a] << " m; at most " << kMaxNodesPerAxis - 2
          << " are allowed: use a coarser mesh spacing";
      throw std::invalid_argument(err.str());
    }
    g.cells[a] = int(n);
    g.nodes[a] = int(n) + 2;
    g.blocks[a] = (g.nodes[a] + kFieldBlock - 1) / kFieldBlock;
    g.cell[a] = float(box_size[a] / n);
  }
  if (g.block_count() > kMaxBlocks) {
    std::ostringstream err;
    err << "surface mesh: grid spacing " << grid_spacing << " m gives a grid of "
        << g.cells.transpose() << " cells, too many to index: use a coarser mesh spacing";
    throw std::invalid_argument(err.str());
  }
  return g;
}

int SparseField::slot(int bx, int by, int bz) const {
  if (bx < 0 || by < 0 || bz < 0 || bx >= grid_.blocks.x() || by >= grid_.blocks.y() ||
      bz >= grid_.blocks.z())
    return -1;
  return slot_[grid_.block_index(bx, by, bz)];
}

void SparseField::prepare(const SurfaceGrid& grid, const float* positions, std::size_t n,
                          const Eigen::Quaternionf& world_from_box, float kernel_radius,
                          float spacing) {
  grid_ = grid;
  reach_ = Eigen::Vector3f::Constant(kernel_radius).cwiseQuotient(grid.cell);
  scale_ = grid.cell / kernel_radius;
  // d^3 * 315/(64 pi h^9) (h^2 - r^2)^3 = 315/(64 pi) (d/h)^3 (1 - r^2/h^2)^3.
  const double ratio = double(spacing) / kernel_radius;
  weight_ = float(315.0 / (64.0 * std::numbers::pi) * ratio * ratio * ratio);

  make_splats(positions, n, world_from_box.conjugate(), kernel_radius);
  bin_splats();

  values_.resize(active_.size() * kFieldBlockNodes);
}

void SparseField::make_splats(const float* positions, std::size_t n,
                              const Eigen::Quaternionf& box_from_world, float kernel_radius) {
  const Eigen::Matrix3f rotation = box_from_world.toRotationMatrix();
  const Eigen::Array3f half = 0.5f * grid_.box_size.array();
  const Eigen::Array3f wall_high = grid_.cells.cast<float>().array() + 0.5f;
  // Per axis, the coordinate itself and its mirror images across the walls within reach: across
  // the low wall (node coordinate 1/2) g -> 1 - g, across the high one g -> 2N + 1 - g.
  const auto images = [&](std::size_t i, float(&choices)[3][3], int(&count)[3]) {
    const Eigen::Vector3f world = Eigen::Map<const Eigen::Vector3f>(positions + 3 * i);
    const Eigen::Array3f box = (rotation * world).array().max(-half).min(half);
    const Eigen::Array3f g = (box + half) / grid_.cell.array() + 0.5f;
    for (int a = 0; a < 3; ++a) {
      count[a] = 0;
      choices[a][count[a]++] = g[a];
      if ((g[a] - 0.5f) * grid_.cell[a] < kernel_radius) choices[a][count[a]++] = 1.0f - g[a];
      if ((wall_high[a] - g[a]) * grid_.cell[a] < kernel_radius)
        choices[a][count[a]++] = 2.0f * wall_high[a] - g[a];
    }
    return count[0] * count[1] * count[2];
  };

  // Count, offsets, fill: the splats come out in particle order whatever the thread count.
  splat_offset_.resize(n + 1);
  const long count = long(n);
  long first_bad = count;
#pragma omp parallel for schedule(static) reduction(min : first_bad)
  for (long i = 0; i < count; ++i) {
    if (!Eigen::Map<const Eigen::Vector3f>(positions + 3 * i).allFinite()) {
      first_bad = std::min(first_bad, i);
      splat_offset_[i + 1] = 0;
      continue;
    }
    float choices[3][3];
    int counts[3];
    splat_offset_[i + 1] = std::uint32_t(images(std::size_t(i), choices, counts));
  }
  if (first_bad < count) {
    std::ostringstream err;
    err << "surface mesh: particle " << first_bad << " has a non-finite position "
        << Eigen::Map<const Eigen::Vector3f>(positions + 3 * first_bad).transpose();
    throw std::invalid_argument(err.str());
  }
  splat_offset_[0] = 0;
  for (std::size_t i = 0; i < n; ++i) splat_offset_[i + 1] += splat_offset_[i];
  splats_.resize(splat_offset_[n]);
#pragma omp parallel for schedule(static)
  for (long i = 0; i < count; ++i) {
    float choices[3][3];
    int counts[3];
    images(std::size_t(i), choices, counts);
    Eigen::Vector3f* out = splats_.data() + splat_offset_[i];
    for (int z = 0; z < counts[2]; ++z)
      for (int y = 0; y < counts[1]; ++y)
        for (int x = 0; x < counts[0]; ++x) *out++ = {choices[0][x], choices[1][y], choices[2][z]};
  }
}

void SparseField::bin_splats() {
  const std::size_t blocks = grid_.block_count();
  const Eigen::Array3i first_node = Eigen::Array3i::Ones();
  const Eigen::Array3i last_node = grid_.cells.array();  // interior nodes 1 .. N
  const Eigen::Array3i last_any = grid_.nodes.array() - 1;

  // Node range of a splat: interior nodes closer than the kernel radius; false when none.
  const auto node_range = [&](const Eigen::Vector3f& g, Eigen::Array3i& lo, Eigen::Array3i& hi) {
    for (int a = 0; a < 3; ++a) {
      lo[a] = std::max(first_node[a], int(std::ceil(g[a] - reach_[a])));
      hi[a] = std::min(last_node[a], int(std::floor(g[a] + reach_[a])));
      if (lo[a] > hi[a]) return false;
    }
    return true;
  };

  // Each thread takes a contiguous range of splats and keeps its own per-block counts and marks;
  // the lists are then laid out block by block, thread by thread, which is splat order: the
  // field's sums, and so the mesh, do not depend on the thread count.
  const int max_threads = omp_get_max_threads();
  thread_counts_.assign(std::size_t(max_threads) * blocks, 0);
  thread_marks_.assign(std::size_t(max_threads) * blocks, 0);
  list_start_.resize(blocks + 1);
  slot_.resize(blocks);
  const std::size_t total = splats_.size();
#pragma omp parallel
  {
    const int t = omp_get_thread_num(), threads = omp_get_num_threads();
    const std::size_t s0 = total * t / threads, s1 = total * (t + 1) / threads;
    std::uint32_t* counts = thread_counts_.data() + std::size_t(t) * blocks;
    std::uint8_t* marks = thread_marks_.data() + std::size_t(t) * blocks;
    Eigen::Array3i lo, hi;
    // Pass 1: count the splats each block receives, and mark the blocks holding a node within
    // one node of a splat's range, so that every node with a value has its neighbours stored too
    // (marching cubes reads the cell corners, central differences the neighbours).
    for (std::size_t s = s0; s < s1; ++s) {
      if (!node_range(splats_[s], lo, hi)) continue;
      const Eigen::Array3i b0 = lo / kFieldBlock, b1 = hi / kFieldBlock;
      for (int bz = b0.z(); bz <= b1.z(); ++bz)
        for (int by = b0.y(); by <= b1.y(); ++by)
          for (int bx = b0.x(); bx <= b1.x(); ++bx) ++counts[grid_.block_index(bx, by, bz)];
      const Eigen::Array3i m0 = (lo - 1).max(0) / kFieldBlock;
      const Eigen::Array3i m1 = (hi + 1).min(last_any) / kFieldBlock;
      for (int bz = m0.z(); bz <= m1.z(); ++bz)
        for (int by = m0.y(); by <= m1.y(); ++by)
          for (int bx = m0.x(); bx <= m1.x(); ++bx) marks[grid_.block_index(bx, by, bz)] = 1;
    }
#pragma omp barrier
#pragma omp single
    {
      // Counts become each thread's first position in each block's list.
      std::uint32_t running = 0;
      active_.clear();
      for (std::size_t b = 0; b < blocks; ++b) {
        list_start_[b] = running;
        bool marked = false;
        for (int u = 0; u < threads; ++u) {
          std::uint32_t& c = thread_counts_[std::size_t(u) * blocks + b];
          const std::uint32_t here = c;
          c = running;
          running += here;
          marked = marked || thread_marks_[std::size_t(u) * blocks + b];
        }
        slot_[b] = marked ? int(active_.size()) : -1;
        if (marked) active_.push_back(int(b));
      }
      list_start_[blocks] = running;
      list_.resize(running);
    }
    // Pass 2: each thread writes its splats at its positions.
    for (std::size_t s = s0; s < s1; ++s) {
      if (!node_range(splats_[s], lo, hi)) continue;
      const Eigen::Array3i b0 = lo / kFieldBlock, b1 = hi / kFieldBlock;
      for (int bz = b0.z(); bz <= b1.z(); ++bz)
        for (int by = b0.y(); by <= b1.y(); ++by)
          for (int bx = b0.x(); bx <= b1.x(); ++bx)
            list_[counts[grid_.block_index(bx, by, bz)]++] = std::uint32_t(s);
    }
  }
}

void SparseField::sample(int slot) {
  const int block = active_[slot];
  float* out = values_.data() + std::size_t(slot) * kFieldBlockNodes;
  std::fill(out, out + kFieldBlockNodes, 0.0f);
  const int bx = block % grid_.blocks.x();
  const int by = (block / grid_.blocks.x()) % grid_.blocks.y();
  const int bz = block / (grid_.blocks.x() * grid_.blocks.y());
  const Eigen::Array3i origin(bx * kFieldBlock, by * kFieldBlock, bz * kFieldBlock);
  const Eigen::Array3i lo_limit = origin.max(1);
  const Eigen::Array3i hi_limit = (origin + kFieldBlock - 1).min(grid_.cells.array());

  // Nodes outside the interior (padding, or beyond the grid) get a squared distance that no
  // splat reaches, so that whole block rows can be updated at once (one SIMD vector of 8).
  constexpr float kOutOfReach = 4.0f;
  using Row = Eigen::Array<float, kFieldBlock, 1>;
  // Locals, not members: stores to the block cannot alias them, so the row loop vectorises.
  const float weight = weight_;
  const Eigen::Vector3f reach = reach_, scale = scale_;
  for (std::uint32_t k = list_start_[block]; k < list_start_[block + 1]; ++k) {
    const Eigen::Vector3f& g = splats_[list_[k]];
    int lo[3], hi[3];
    for (int a = 1; a < 3; ++a) {
      lo[a] = std::max(lo_limit[a], int(std::ceil(g[a] - reach[a])));
      hi[a] = std::min(hi_limit[a], int(std::floor(g[a] + reach[a])));
    }
    if (lo[1] > hi[1] || lo[2] > hi[2]) continue;
    // Squared distances along x in units of h^2, for the whole block row.
    Row ux2;
    for (int i = 0; i < kFieldBlock; ++i) {
      const int x = origin[0] + i;
      const float u = (float(x) - g[0]) * scale[0];
      ux2[i] = (x >= lo_limit[0] && x <= hi_limit[0]) ? u * u : kOutOfReach;
    }
    for (int z = lo[2]; z <= hi[2]; ++z) {
      const float uz = (float(z) - g[2]) * scale[2];
      const float disc = 1.0f - uz * uz;
      if (disc <= 0) continue;
      // Rows of this plane that the sphere of radius h cuts: |y - g_y| < sqrt(1 - uz^2) h/cell.
      const float half_chord = std::sqrt(disc) / scale[1];
      const int y0 = std::max(lo[1], int(std::ceil(g[1] - half_chord)));
      const int y1 = std::min(hi[1], int(std::floor(g[1] + half_chord)));
      for (int y = y0; y <= y1; ++y) {
        const float uy = (float(y) - g[1]) * scale[1];
        const float q_yz = disc - uy * uy;
        Eigen::Map<Row> row(out + ((z - origin[2]) * kFieldBlock + (y - origin[1])) * kFieldBlock);
        const Row q = (q_yz - ux2).max(0.0f);
        row += weight * q * q * q;
      }
    }
  }
}

}  // namespace sph
