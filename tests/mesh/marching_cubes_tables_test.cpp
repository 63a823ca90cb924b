// The derived case table, checked case by case and for every pair of cells that share a face.
#include <gtest/gtest.h>

#include <map>
#include <set>
#include <utility>

#include "marching_cubes_tables.h"

namespace sph::mc {
namespace {

bool crosses(int mask, int edge) {
  return ((mask >> kCellEdges[edge].low) & 1) != ((mask >> kCellEdges[edge].high) & 1);
}

// The directed edges of a case's triangles that no other triangle of the case uses in reverse:
// the loop where the cell's surface meets the cell's faces.
std::set<std::pair<int, int>> border(int mask) {
  std::multiset<std::pair<int, int>> directed;
  const CaseTriangles& c = case_table()[mask];
  for (int t = 0; t < c.count; ++t)
    for (int k = 0; k < 3; ++k) directed.emplace(c.edges[3 * t + k], c.edges[3 * t + (k + 1) % 3]);
  std::set<std::pair<int, int>> out;
  for (const auto& [a, b] : directed)
    if (!directed.count({b, a})) out.emplace(a, b);
  return out;
}

TEST(MarchingCubesTable, EachCaseUsesExactlyItsCrossedEdges) {
  for (int mask = 0; mask < 256; ++mask) {
    const CaseTriangles& c = case_table()[mask];
    std::set<int> used(c.edges.begin(), c.edges.begin() + 3 * c.count);
    for (int e = 0; e < 12; ++e)
      EXPECT_EQ(used.count(e) == 1, crosses(mask, e)) << "case " << mask << " edge " << e;
    for (int t = 0; t < c.count; ++t) {
      const auto* v = &c.edges[3 * t];
      EXPECT_TRUE(v[0] != v[1] && v[1] != v[2] && v[0] != v[2]) << "case " << mask;
    }
  }
  EXPECT_EQ(case_table()[0].count, 0);
  EXPECT_EQ(case_table()[255].count, 0);
}

bool has_ambiguous_face(int mask) {
  for (int axis = 0; axis < 3; ++axis) {
    const int u = 1 << (axis + 1) % 3, v = 1 << (axis + 2) % 3;
    for (int side = 0; side < 2; ++side) {
      const int base = side << axis;
      const int c[4] = {base, base | u, base | u | v, base | v};  // cyclic order
      const auto in = [&](int i) { return (mask >> c[i]) & 1; };
      if (in(0) == in(2) && in(1) == in(3) && in(0) != in(1)) return true;
    }
  }
  return false;
}

TEST(MarchingCubesTable, ComplementaryCasesMirrorUnlessAFaceIsAmbiguous) {
  // Swapping inside and outside reverses the surface, except where an ambiguous face is cut
  // the other way (inside corners are always the ones joined).
  int unambiguous = 0;
  for (int mask = 1; mask < 255; ++mask) {
    std::set<std::pair<int, int>> reversed;
    for (const auto& [x, y] : border(255 - mask)) reversed.emplace(y, x);
    if (has_ambiguous_face(mask)) {
      EXPECT_NE(border(mask), reversed) << "case " << mask;
    } else {
      ++unambiguous;
      EXPECT_EQ(border(mask), reversed) << "case " << mask;
    }
  }
  EXPECT_GT(unambiguous, 100);
}

// A triangle edge inside a cell (used by two of its triangles) must not lie on a cell face: the
// neighbour across that face could use the same edge too, and it would join four triangles.
TEST(MarchingCubesTable, InnerEdgesStayOffTheFaces) {
  const auto on_one_face = [](int a, int b) {
    const CellEdge &x = kCellEdges[a], &y = kCellEdges[b];
    for (int axis = 0; axis < 3; ++axis) {
      if (x.axis == axis || y.axis == axis) continue;
      if (((x.low >> axis) & 1) == ((y.low >> axis) & 1)) return true;
    }
    return false;
  };
  for (int mask = 0; mask < 256; ++mask) {
    const CaseTriangles& c = case_table()[mask];
    const auto outer = border(mask);
    for (int t = 0; t < c.count; ++t)
      for (int k = 0; k < 3; ++k) {
        const int a = c.edges[3 * t + k], b = c.edges[3 * t + (k + 1) % 3];
        if (outer.count({a, b})) continue;
        EXPECT_FALSE(on_one_face(a, b)) << "case " << mask << " inner edge " << a << "-" << b;
      }
  }
}

// Two cells sharing a face with the same corner values there must cut it with the same segments,
// run in opposite directions (each cell's winding is seen from its own outside).
TEST(MarchingCubesTable, CellsSharingAFaceAgreeOnIt) {
  for (int axis = 0; axis < 3; ++axis) {
    // Edges on the high face (axis coordinate 1) of the low cell, and the same edges as edges of
    // the high cell's low face.
    std::map<int, int> to_upper;
    for (int e = 0; e < 12; ++e) {
      const CellEdge& edge = kCellEdges[e];
      if (edge.axis == axis || !((edge.low >> axis) & 1)) continue;
      for (int f = 0; f < 12; ++f)
        if (kCellEdges[f].axis == edge.axis && kCellEdges[f].low == (edge.low & ~(1 << axis)))
          to_upper[e] = f;
    }
    for (int lower = 0; lower < 256; ++lower)
      for (int upper = 0; upper < 256; ++upper) {
        bool same_face = true;
        for (int c = 0; c < 8; ++c)
          if ((c >> axis) & 1)
            same_face &= ((lower >> c) & 1) == ((upper >> (c & ~(1 << axis))) & 1);
        if (!same_face) continue;
        std::set<std::pair<int, int>> a, b;
        for (const auto& [x, y] : border(lower))
          if (to_upper.count(x) && to_upper.count(y)) a.emplace(to_upper[y], to_upper[x]);
        const std::set<int> face_edges = [&] {
          std::set<int> s;
          for (const auto& [e, f] : to_upper) s.insert(f);
          return s;
        }();
        for (const auto& [x, y] : border(upper))
          if (face_edges.count(x) && face_edges.count(y)) b.emplace(x, y);
        ASSERT_EQ(a, b) << "axis " << axis << " cases " << lower << " / " << upper;
      }
  }
}

}  // namespace
}  // namespace sph::mc
