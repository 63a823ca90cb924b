// The marching-cubes case table (Lorensen & Cline 1987): for each of the 256 inside/outside
// patterns of a cell's corners, the triangles of the surface inside that cell, as cell edges.
//
// The table is not typed in: it is derived at compile time (marching_cubes_tables.cpp) by
// tracing, on each of the cell's six faces, the segments where the surface crosses that face,
// chaining them into closed loops and triangulating each loop as a fan. An ambiguous face (two
// diagonal corners inside, the other two outside) is always resolved the same way: the inside
// corners are joined across the face. The rule depends only on the face's four corners, so two
// cells that share a face always agree on it, and the surface of a whole grid is closed and
// manifold (no cracks, no edge used by more than two triangles).
#pragma once

#include <array>
#include <cstdint>

namespace sph::mc {

// Corner c of a cell sits at offset ((c >> 0) & 1, (c >> 1) & 1, (c >> 2) & 1) from the cell's
// lowest node. A case is the 8-bit mask of the corners that are inside the fluid.
constexpr int corner_offset(int corner, int axis) {
  return (corner >> axis) & 1;
}

// Edge e runs along `axis` from corner `low` to corner `high` = low | (1 << axis). Edges 0-3 run
// along x, 4-7 along y, 8-11 along z.
struct CellEdge {
  std::uint8_t low;
  std::uint8_t high;
  std::uint8_t axis;
};

constexpr std::array<CellEdge, 12> make_cell_edges() {
  std::array<CellEdge, 12> edges{};
  int k = 0;
  for (int axis = 0; axis < 3; ++axis)
    for (int c = 0; c < 8; ++c)
      if (corner_offset(c, axis) == 0)
        edges[k++] = {std::uint8_t(c), std::uint8_t(c | (1 << axis)), std::uint8_t(axis)};
  return edges;
}
inline constexpr std::array<CellEdge, 12> kCellEdges = make_cell_edges();

// No case needs more than five triangles (checked when the table is built).
inline constexpr int kMaxCaseTriangles = 5;

struct CaseTriangles {
  std::uint8_t count = 0;  // triangles
  // 3 edges per triangle, counter-clockwise seen from outside the fluid (the right-hand normal
  // points out of the fluid).
  std::array<std::uint8_t, 3 * kMaxCaseTriangles> edges{};
};

const std::array<CaseTriangles, 256>& case_table();

}  // namespace sph::mc
