// SurfaceMesher: the field (surface_field.cpp) is contoured block by block in three parallel
// passes, so that the output's order, and so the mesh, does not depend on the thread count:
//   1. count: per block, the edges it owns that the surface crosses (one vertex each) and the
//      triangles of its cells; prefix sums give each block its range in the output;
//   2. vertices: positions interpolated along the edges, normals from the field's gradient;
//      each edge's vertex id is stored, which is the de-duplication by edge key;
//   3. triangles: from the case table (marching_cubes_tables.h), by looking up edge ids, also
//      those owned by the neighbouring blocks.
// A node owns the three edges from it towards +x, +y and +z.
#include "sph/surface_mesh.h"

#include <omp.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <sstream>
#include <stdexcept>

#include "marching_cubes_tables.h"
#include "surface_field.h"

namespace sph {

namespace {

constexpr int B = kFieldBlock;
// A block's values with an apron from its neighbours: local coordinates -1 .. B + 1, enough for
// the cells starting in the block (corners up to B) and central differences at those corners.
constexpr int kExt = B + 3;
constexpr int kExtNodes = kExt * kExt * kExt;
constexpr int ext_index(int x, int y, int z) {
  return ((z + 1) * kExt + (y + 1)) * kExt + (x + 1);
}
constexpr int kExtStride[3] = {1, kExt, kExt* kExt};
constexpr int local_index(int x, int y, int z) {
  return (z * B + y) * B + x;
}

// An interpolated vertex never sits within this fraction of a cell of a node, so no triangle
// collapses to zero area (three points on distinct edges of a cube, each strictly inside its
// edge, are never collinear).
constexpr float kEdgeMargin = 0.01f;

Eigen::Vector3i block_coords(const SurfaceGrid& grid, int block) {
  return {block % grid.blocks.x(), (block / grid.blocks.x()) % grid.blocks.y(),
          block / (grid.blocks.x() * grid.blocks.y())};
}

// Copies a block and its apron into ext; nodes in inactive blocks or outside the grid are 0.
void gather_extended(const SparseField& field, int block, float* ext) {
  const Eigen::Vector3i b = block_coords(field.grid(), block);
  const float* neighbour[3][3][3];
  for (int oz = -1; oz <= 1; ++oz)
    for (int oy = -1; oy <= 1; ++oy)
      for (int ox = -1; ox <= 1; ++ox) {
        const int s = field.slot(b.x() + ox, b.y() + oy, b.z() + oz);
        neighbour[oz + 1][oy + 1][ox + 1] = s >= 0 ? field.values(s) : nullptr;
      }
  // Along x a row splits into: x = -1 (from the -x block), 0 .. B-1, and B .. B+1 (+x block).
  constexpr int seg_offset[3] = {-1, 0, 1}, seg_first[3] = {B - 1, 0, 0}, seg_len[3] = {1, B, 2};
  for (int z = -1; z <= B + 1; ++z) {
    const int oz = z < 0 ? -1 : (z >= B ? 1 : 0), lz = z - oz * B;
    for (int y = -1; y <= B + 1; ++y) {
      const int oy = y < 0 ? -1 : (y >= B ? 1 : 0), ly = y - oy * B;
      float* dst = ext + ext_index(-1, y, z);
      for (int s = 0; s < 3; ++s) {
        const float* src = neighbour[oz + 1][oy + 1][seg_offset[s] + 1];
        if (src)
          std::memcpy(dst, src + local_index(seg_first[s], ly, lz), seg_len[s] * sizeof(float));
        else
          std::fill(dst, dst + seg_len[s], 0.0f);
        dst += seg_len[s];
      }
    }
  }
}

void check_settings(const SurfaceMeshSettings& s) {
  const auto positive = [](float v) { return std::isfinite(v) && v > 0; };
  std::ostringstream err;
  if (!positive(s.support_radius))
    err << "surface mesh: support radius h = " << s.support_radius
        << " must be a positive length (m)";
  else if (!positive(s.spacing))
    err << "surface mesh: particle spacing d = " << s.spacing
        << " must be a positive length (m); it sets the field's scale d^3";
  else if (!positive(s.iso_level))
    err << "surface mesh: iso level " << s.iso_level
        << " must be positive (the field is 0 outside the fluid, ~1 inside)";
  else if (!(s.kernel_scale >= 0.5f && s.kernel_scale <= 4.0f))
    err << "surface mesh: kernel scale " << s.kernel_scale
        << " must be between 0.5 and 4 (the field's kernel radius in units of h)";
  else if (!s.orientation.coeffs().allFinite() || std::abs(s.orientation.norm() - 1.0f) > 1e-3f)
    err << "surface mesh: orientation " << s.orientation.coeffs().transpose()
        << " (x y z w) must be a unit quaternion";
  if (!err.str().empty()) throw std::invalid_argument(err.str());
}

}  // namespace

struct SurfaceMesher::Workspace {
  SparseField field;
  // Per active block (slot).
  std::vector<std::uint32_t> vertex_offset;    // slots + 1
  std::vector<std::uint32_t> triangle_offset;  // slots + 1
  std::vector<std::uint32_t> cell_count;
  std::vector<std::uint32_t> cells;     // B^3 per slot: local index | case << 16, surface cells
  std::vector<std::uint32_t> edge_ids;  // 3 B^3 per slot: vertex id of each crossed edge
  std::vector<float> scratch;           // kExtNodes per thread
  SurfaceMeshStats stats;

  void count(int slot, float iso, float* ext);
  void vertices(int slot, float iso, const Eigen::Matrix3f& world_from_box, float* ext,
                SurfaceMesh& out);
  void triangles(int slot, SurfaceMesh& out) const;
};

SurfaceMesher::SurfaceMesher() : ws_(std::make_unique<Workspace>()) {}
SurfaceMesher::~SurfaceMesher() = default;

void SurfaceMesher::build(const float* positions, std::size_t n,
                          const SurfaceMeshSettings& settings, SurfaceMesh& out) {
  const double start = omp_get_wtime();
  check_settings(settings);
  const SurfaceGrid grid = SurfaceGrid::make(settings.box_size, settings.grid_spacing);
  if (n > 0 && positions == nullptr)
    throw std::invalid_argument("surface mesh: positions is null for a non-empty particle set");
  Workspace& ws = *ws_;
  ws.stats = SurfaceMeshStats{};
  ws.stats.grid_blocks = grid.block_count();
  out.clear();
  if (n == 0) return;

  const Eigen::Quaternionf orientation = settings.orientation.normalized();
  ws.field.prepare(grid, positions, n, orientation, settings.kernel_scale * settings.support_radius,
                   settings.spacing);

  const int slots = int(ws.field.active_blocks().size());
  ws.scratch.resize(std::size_t(omp_get_max_threads()) * kExtNodes);
  ws.vertex_offset.assign(slots + 1, 0);
  ws.triangle_offset.assign(slots + 1, 0);
  ws.cell_count.resize(slots);
  ws.cells.resize(std::size_t(slots) * B * B * B);
  ws.edge_ids.resize(std::size_t(slots) * 3 * B * B * B);
  const float iso = settings.iso_level;
  const Eigen::Matrix3f world_from_box = orientation.toRotationMatrix();
  double field_done = 0;

  // One parallel region for all passes: on a busy machine every region start costs a wake-up.
#pragma omp parallel
  {
    float* ext = ws.scratch.data() + std::size_t(omp_get_thread_num()) * kExtNodes;
#pragma omp for schedule(dynamic, 4)
    for (int s = 0; s < slots; ++s) ws.field.sample(s);
#pragma omp master
    field_done = omp_get_wtime();
#pragma omp for schedule(dynamic, 4)
    for (int s = 0; s < slots; ++s) ws.count(s, iso, ext);
#pragma omp single
    {
      for (int s = 0; s < slots; ++s) {
        ws.vertex_offset[s + 1] += ws.vertex_offset[s];
        ws.triangle_offset[s + 1] += ws.triangle_offset[s];
      }
      out.vertices.resize(3 * std::size_t(ws.vertex_offset[slots]));
      out.normals.resize(3 * std::size_t(ws.vertex_offset[slots]));
      out.indices.resize(3 * std::size_t(ws.triangle_offset[slots]));
    }
#pragma omp for schedule(dynamic, 4)
    for (int s = 0; s < slots; ++s) ws.vertices(s, iso, world_from_box, ext, out);
#pragma omp for schedule(dynamic, 4)
    for (int s = 0; s < slots; ++s) ws.triangles(s, out);
  }

  const double end = omp_get_wtime();
  ws.stats.field_ms = 1e3 * (field_done - start);
  ws.stats.contour_ms = 1e3 * (end - field_done);
  ws.stats.total_ms = 1e3 * (end - start);
  ws.stats.splats = ws.field.splat_count();
  ws.stats.active_blocks = std::size_t(slots);
}

const SurfaceMeshStats& SurfaceMesher::last_stats() const {
  return ws_->stats;
}

void SurfaceMesher::Workspace::count(int slot, float iso, float* ext) {
  gather_extended(field, field.active_blocks()[slot], ext);
  // Inside flags of the nodes 0 .. B per axis (the corners of the block's cells).
  constexpr int W = B + 1;
  std::uint8_t inside[W * W * W];
  for (int z = 0; z < W; ++z)
    for (int y = 0; y < W; ++y)
      for (int x = 0; x < W; ++x) inside[(z * W + y) * W + x] = ext[ext_index(x, y, z)] > iso;

  std::uint32_t vertices = 0, triangles = 0, cells_here = 0;
  std::uint32_t* cell_out = cells.data() + std::size_t(slot) * B * B * B;
  const auto& table = mc::case_table();
  for (int z = 0; z < B; ++z)
    for (int y = 0; y < B; ++y)
      for (int x = 0; x < B; ++x) {
        const std::uint8_t* c = inside + (z * W + y) * W + x;
        vertices += (c[0] != c[1]) + (c[0] != c[W]) + (c[0] != c[W * W]);
        const int mask = c[0] | c[1] << 1 | c[W] << 2 | c[W + 1] << 3 | c[W * W] << 4 |
                         c[W * W + 1] << 5 | c[W * W + W] << 6 | c[W * W + W + 1] << 7;
        if (mask == 0 || mask == 255) continue;
        cell_out[cells_here++] = std::uint32_t(local_index(x, y, z)) | std::uint32_t(mask) << 16;
        triangles += table[mask].count;
      }
  vertex_offset[slot + 1] = vertices;
  triangle_offset[slot + 1] = triangles;
  cell_count[slot] = cells_here;
}

void SurfaceMesher::Workspace::vertices(int slot, float iso, const Eigen::Matrix3f& world_from_box,
                                        float* ext, SurfaceMesh& out) {
  const int block = field.active_blocks()[slot];
  gather_extended(field, block, ext);
  const SurfaceGrid& grid = field.grid();
  const Eigen::Vector3f origin = (block_coords(grid, block) * B).cast<float>();
  const Eigen::Array3f inv_2cell = 0.5f / grid.cell.array();
  // Central differences of the sampled field, per unit length (1/m).
  const auto gradient = [&](int e) {
    return Eigen::Vector3f((ext[e + kExtStride[0]] - ext[e - kExtStride[0]]) * inv_2cell[0],
                           (ext[e + kExtStride[1]] - ext[e - kExtStride[1]]) * inv_2cell[1],
                           (ext[e + kExtStride[2]] - ext[e - kExtStride[2]]) * inv_2cell[2]);
  };
  std::uint32_t id = vertex_offset[slot];
  std::uint32_t* ids = edge_ids.data() + std::size_t(slot) * 3 * B * B * B;
  for (int z = 0; z < B; ++z)
    for (int y = 0; y < B; ++y)
      for (int x = 0; x < B; ++x) {
        const int e0 = ext_index(x, y, z);
        const float f0 = ext[e0];
        for (int axis = 0; axis < 3; ++axis) {
          const int e1 = e0 + kExtStride[axis];
          const float f1 = ext[e1];
          if ((f0 > iso) == (f1 > iso)) continue;
          Eigen::Vector3f node = origin + Eigen::Vector3f(float(x), float(y), float(z));
          // An edge to a padding node crosses a wall halfway: the fluid ends on the wall.
          const bool through_wall = node[axis] == 0 || node[axis] == float(grid.cells[axis]);
          const float t = through_wall
                              ? 0.5f
                              : std::clamp((iso - f0) / (f1 - f0), kEdgeMargin, 1.0f - kEdgeMargin);
          node[axis] += t;
          const Eigen::Vector3f p = world_from_box * grid.box_position(node);
          // The field grows into the fluid, so the outward normal is -grad f.
          Eigen::Vector3f normal = -((1.0f - t) * gradient(e0) + t * gradient(e1));
          const float length = normal.norm();
          if (length > 1e-12f && std::isfinite(length)) {
            normal /= length;
          } else {  // a flat spot of the field: fall back to the edge, towards its outside end
            normal = Eigen::Vector3f::Unit(axis) * (f0 > iso ? 1.0f : -1.0f);
          }
          normal = world_from_box * normal;
          std::memcpy(out.vertices.data() + 3 * std::size_t(id), p.data(), 3 * sizeof(float));
          std::memcpy(out.normals.data() + 3 * std::size_t(id), normal.data(), 3 * sizeof(float));
          ids[axis * B * B * B + local_index(x, y, z)] = id++;
        }
      }
}

void SurfaceMesher::Workspace::triangles(int slot, SurfaceMesh& out) const {
  const int block = field.active_blocks()[slot];
  const Eigen::Vector3i b = block_coords(field.grid(), block);
  // The edge-id tables of this block and of the +x, +y, +z neighbours an edge may belong to;
  // they are active because every crossed edge has an end with a value (see SparseField).
  const std::uint32_t* owner[8];
  for (int o = 0; o < 8; ++o) {
    const int s = field.slot(b.x() + (o & 1), b.y() + (o >> 1 & 1), b.z() + (o >> 2 & 1));
    owner[o] = s >= 0 ? edge_ids.data() + std::size_t(s) * 3 * B * B * B : nullptr;
  }
  const auto& table = mc::case_table();
  std::uint32_t* dst = out.indices.data() + 3 * std::size_t(triangle_offset[slot]);
  const std::uint32_t* records = cells.data() + std::size_t(slot) * B * B * B;
  for (std::uint32_t k = 0; k < cell_count[slot]; ++k) {
    const int local = int(records[k] & 0xffff), mask = int(records[k] >> 16);
    const int cx = local % B, cy = local / B % B, cz = local / (B * B);
    const mc::CaseTriangles& tris = table[mask];
    for (int i = 0; i < 3 * tris.count; ++i) {
      const mc::CellEdge& edge = mc::kCellEdges[tris.edges[i]];
      int n[3] = {cx + mc::corner_offset(edge.low, 0), cy + mc::corner_offset(edge.low, 1),
                  cz + mc::corner_offset(edge.low, 2)};
      int o = 0;
      for (int a = 0; a < 3; ++a)
        if (n[a] == B) {
          n[a] = 0;
          o |= 1 << a;
        }
      *dst++ = owner[o][edge.axis * B * B * B + local_index(n[0], n[1], n[2])];
    }
  }
}

}  // namespace sph
