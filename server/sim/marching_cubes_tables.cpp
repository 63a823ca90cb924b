#include "marching_cubes_tables.h"

#include <stdexcept>

namespace sph::mc {
namespace {

using Vec = std::array<int, 3>;

// Positions are doubled so that edge midpoints have integer coordinates.
constexpr Vec corner_position(int corner) {
  return {2 * corner_offset(corner, 0), 2 * corner_offset(corner, 1), 2 * corner_offset(corner, 2)};
}

constexpr Vec edge_midpoint(int edge) {
  Vec p = corner_position(kCellEdges[edge].low);
  p[kCellEdges[edge].axis] += 1;
  return p;
}

constexpr int find_edge(int a, int b) {
  for (int e = 0; e < 12; ++e)
    if ((kCellEdges[e].low == a && kCellEdges[e].high == b) ||
        (kCellEdges[e].low == b && kCellEdges[e].high == a))
      return e;
  throw std::logic_error("corners are not joined by a cell edge");
}

// A face of the cell: its four corners in cyclic order and its outward normal axis and sign.
struct Face {
  int axis = 0;
  int sign = 0;  // -1 for the low face, +1 for the high face
  std::array<int, 4> corners{};
};

constexpr std::array<Face, 6> make_faces() {
  std::array<Face, 6> faces{};
  for (int axis = 0; axis < 3; ++axis) {
    const int u = (axis + 1) % 3, v = (axis + 2) % 3;
    for (int side = 0; side < 2; ++side) {
      Face& f = faces[2 * axis + side];
      f.axis = axis;
      f.sign = side ? 1 : -1;
      const int base = side << axis;
      f.corners = {base, base | (1 << u), base | (1 << u) | (1 << v), base | (1 << v)};
    }
  }
  return faces;
}

// ((b - a) x (t - a)) . n for the face's outward normal n: which side of the segment a -> b the
// point t lies on, seen from outside the cell.
constexpr int side_of(const Vec& a, const Vec& b, const Vec& t, const Face& face) {
  const Vec d{b[0] - a[0], b[1] - a[1], b[2] - a[2]};
  const Vec w{t[0] - a[0], t[1] - a[1], t[2] - a[2]};
  const Vec c{d[1] * w[2] - d[2] * w[1], d[2] * w[0] - d[0] * w[2], d[0] * w[1] - d[1] * w[0]};
  return c[face.axis] * face.sign;
}

struct Loops {
  std::array<int, 12> next{};  // next[e]: the crossing edge after e along its loop, or -1
};

// Chains the surface's crossings of each face into directed segments. Each segment is directed
// so that the fluid lies on its right seen from outside the cell; chained around the cell, the
// loops then wind counter-clockwise seen from outside the fluid.
constexpr Loops trace_segments(int mask) {
  Loops loops;
  loops.next.fill(-1);
  std::array<int, 12> incoming{};
  const auto inside = [mask](int corner) { return (mask >> corner) & 1; };
  for (const Face& face : make_faces()) {
    std::array<int, 4> edge{};
    int crossings = 0;
    for (int i = 0; i < 4; ++i) {
      edge[i] = find_edge(face.corners[i], face.corners[(i + 1) % 4]);
      crossings += inside(face.corners[i]) != inside(face.corners[(i + 1) % 4]);
    }
    // Segments as (edge, edge, a corner on one side of the segment).
    std::array<std::array<int, 3>, 2> segments{};
    int count = 0;
    if (crossings == 2) {
      int first = -1, second = -1, fluid_corner = -1;
      for (int i = 0; i < 4; ++i) {
        if (inside(face.corners[i])) fluid_corner = face.corners[i];
        if (inside(face.corners[i]) != inside(face.corners[(i + 1) % 4]))
          (first < 0 ? first : second) = edge[i];
      }
      segments[count++] = {first, second, fluid_corner};
    } else if (crossings == 4) {
      // Ambiguous face: join the inside corners, i.e. cut off each outside corner on its own.
      for (int i = 0; i < 4; ++i)
        if (!inside(face.corners[i]))
          segments[count++] = {edge[(i + 3) % 4], edge[i], face.corners[i]};
    }
    for (int s = 0; s < count; ++s) {
      int a = segments[s][0], b = segments[s][1];
      const int corner = segments[s][2];
      const int side = side_of(edge_midpoint(a), edge_midpoint(b), corner_position(corner), face);
      // side > 0: the corner is on the left. Fluid must be on the right, outside on the left.
      if ((side > 0) == bool(inside(corner))) {
        const int t = a;
        a = b;
        b = t;
      }
      if (loops.next[a] >= 0) throw std::logic_error("two segments leave one edge");
      loops.next[a] = b;
      ++incoming[b];
    }
  }
  for (int e = 0; e < 12; ++e) {
    const bool crosses = inside(kCellEdges[e].low) != inside(kCellEdges[e].high);
    if (crosses != (loops.next[e] >= 0) || incoming[e] != int(crosses))
      throw std::logic_error("a crossing edge is not on exactly one loop");
  }
  return loops;
}

// Two cell edges lie on a common face of the cell.
constexpr bool share_face(int ea, int eb) {
  for (const Face& face : make_faces()) {
    int on = 0;
    for (int i = 0; i < 4; ++i) {
      const int e = find_edge(face.corners[i], face.corners[(i + 1) % 4]);
      on += (e == ea) + (e == eb);
    }
    if (on == 2) return true;
  }
  return false;
}

constexpr CaseTriangles triangulate(int mask) {
  const Loops loops = trace_segments(mask);
  CaseTriangles out;
  std::array<bool, 12> visited{};
  for (int first = 0; first < 12; ++first) {
    if (loops.next[first] < 0 || visited[first]) continue;
    std::array<int, 12> loop{};
    int size = 0;
    for (int e = first; size == 0 || e != first; e = loops.next[e]) {
      visited[e] = true;
      loop[size++] = e;
    }
    // Triangulate as a fan from a vertex whose diagonals all cross the cell's inside. A diagonal
    // between two edges of one face would lie on that face, and the neighbouring cell, which
    // sees the same face, could draw the same diagonal: four triangles on one edge. Such chords
    // only arise at an ambiguous face that one loop crosses twice.
    int start = -1;
    for (int s = 0; s < size && start < 0; ++s) {
      bool ok = true;
      for (int k = 2; k + 1 < size; ++k) ok = ok && !share_face(loop[s], loop[(s + k) % size]);
      if (ok) start = s;
    }
    if (start < 0) throw std::logic_error("no fan of a loop keeps its diagonals off the faces");
    for (int k = 1; k + 1 < size; ++k) {
      if (out.count == kMaxCaseTriangles) throw std::logic_error("more than five triangles");
      out.edges[3 * out.count + 0] = std::uint8_t(loop[start]);
      out.edges[3 * out.count + 1] = std::uint8_t(loop[(start + k) % size]);
      out.edges[3 * out.count + 2] = std::uint8_t(loop[(start + k + 1) % size]);
      ++out.count;
    }
  }
  return out;
}

constexpr std::array<CaseTriangles, 256> make_case_table() {
  std::array<CaseTriangles, 256> table{};
  for (int mask = 0; mask < 256; ++mask) table[mask] = triangulate(mask);
  return table;
}

// A compile-time constant: a table that could not be built fails the build, not a run.
constexpr std::array<CaseTriangles, 256> kCaseTable = make_case_table();

}  // namespace

const std::array<CaseTriangles, 256>& case_table() {
  return kCaseTable;
}

}  // namespace sph::mc
