// The scalar field that the surface mesh is the iso-surface of, sampled sparsely on a grid in the
// container's frame. Used by SurfaceMesher (surface_mesh.cpp); kept apart so that each stage reads
// on its own: grid geometry, particle splatting, marching cubes.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <vector>

namespace sph {

// The field is stored in cubic blocks of kFieldBlock^3 nodes; only blocks near particles exist.
inline constexpr int kFieldBlock = 8;
inline constexpr int kFieldBlockNodes = kFieldBlock * kFieldBlock * kFieldBlock;

// The sampling grid, in the box frame (box centred at the origin). The box is tiled exactly by
// N cells per axis (the cell edge is box size / N, within half a cell of the requested spacing);
// the nodes sit at the cells' centres. One more node lies outside each wall, a cell-centre's
// distance beyond it; it is never given a value (always 0, outside the fluid), so the surface
// closes where the fluid touches a wall. Node i along an axis, i = 0 .. N + 1, is at box
// coordinate -size/2 + (i - 1/2) * cell, so the walls are at node coordinates 1/2 and N + 1/2.
struct SurfaceGrid {
  Eigen::Vector3i cells{0, 0, 0};   // N per axis
  Eigen::Vector3i nodes{0, 0, 0};   // N + 2 per axis
  Eigen::Vector3i blocks{0, 0, 0};  // ceil(nodes / kFieldBlock) per axis
  Eigen::Vector3f cell{0, 0, 0};    // cell edge per axis, m
  Eigen::Vector3f box_size{0, 0, 0};

  // Throws std::invalid_argument when the box or spacing is not a positive finite length or the
  // grid would be unreasonably large.
  static SurfaceGrid make(const Eigen::Vector3f& box_size, float grid_spacing);

  std::size_t block_count() const { return std::size_t(blocks.x()) * blocks.y() * blocks.z(); }
  int block_index(int bx, int by, int bz) const { return (bz * blocks.y() + by) * blocks.x() + bx; }
  // Box-frame position (m) of a point given in node coordinates.
  Eigen::Vector3f box_position(const Eigen::Vector3f& node_coords) const {
    return (node_coords.array() - 0.5f) * cell.array() - 0.5f * box_size.array();
  }
};

// f(x) = sum_j d^3 W_poly6(|x - x_j|, r), r the kernel radius (h, or a multiple of it): the
// fluid's smoothed volume fraction. It is about 1
// inside a fluid at rest density (m = rho0 d^3 makes it rho / rho0) and falls to 1/2 where a flat
// free surface is, by the kernel's symmetry. Particles within the kernel radius of a wall are
// mirrored across it (and across two or three walls near an edge or corner), as if the fluid went
// on behind the wall: the field stays ~1 up to the wall, so a pool is flat right up to the walls
// and the closing face along a wall lies on the wall (halfway between the last node inside and the
// padding node).
class SparseField {
 public:
  // Prepares the field for n particles (packed x y z, world frame) in a box with orientation
  // world_from_box: mirror images, binning, active blocks. Positions are clamped into the box: the
  // solver keeps particles inside and the mesh cannot represent fluid beyond the walls. Throws
  // std::invalid_argument on a non-finite position. Reuses its buffers: allocates only when the
  // fluid needs more than ever before. The values are then made by sample(), once per slot.
  void prepare(const SurfaceGrid& grid, const float* positions, std::size_t n,
               const Eigen::Quaternionf& world_from_box, float kernel_radius, float spacing);
  // Sums the splats into one active block; distinct slots may be sampled concurrently.
  void sample(int slot);

  const SurfaceGrid& grid() const { return grid_; }
  // Blocks that hold values, in increasing block index. Every node with a non-zero value and its
  // 26 neighbours lie in active blocks.
  const std::vector<int>& active_blocks() const { return active_; }
  std::size_t splat_count() const { return splats_.size(); }
  // The storage slot of a block (its position in active_blocks()), or -1 when it is not active.
  int slot(int block) const { return slot_[block]; }
  int slot(int bx, int by, int bz) const;  // -1 also outside the block grid
  // kFieldBlockNodes values, x fastest.
  const float* values(int slot) const {
    return values_.data() + std::size_t(slot) * kFieldBlockNodes;
  }

 private:
  void make_splats(const float* positions, std::size_t n, const Eigen::Quaternionf& box_from_world,
                   float kernel_radius);
  void bin_splats();

  SurfaceGrid grid_;
  Eigen::Vector3f reach_{0, 0, 0};  // kernel radius r in node units per axis
  Eigen::Vector3f scale_{0, 0, 0};  // cell / r per axis
  float weight_ = 0;                // 315/(64 pi) (d/r)^3: d^3 W_poly6 = weight_ (1 - x^2/r^2)^3

  std::vector<Eigen::Vector3f> splats_;       // particles and their mirror images, node coords
  std::vector<std::uint32_t> splat_offset_;   // per particle + 1: its first splat
  std::vector<std::uint32_t> thread_counts_;  // per thread and block: splats, then positions
  std::vector<std::uint8_t> thread_marks_;    // per thread and block: near a particle
  std::vector<std::uint32_t> list_start_;     // per block + 1: start of its splat list
  std::vector<std::uint32_t> list_;           // splat indices, grouped by the block they touch
  std::vector<int> slot_;                     // per block
  std::vector<int> active_;                   // active block indices
  std::vector<float> values_;                 // per active slot, kFieldBlockNodes each
};

}  // namespace sph
