// The closed-mesh oracle (sph/surface_mesh_check.h) that the surface-mesh tests rely on, fed
// meshes with one known defect each: it must name the defect, and accept the intact mesh.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "sph/surface_mesh_check.h"

namespace sph {
namespace {

// A regular tetrahedron around the origin, counter-clockwise seen from outside (volume 8/3).
SurfaceMesh tetrahedron(float shift = 0) {
  SurfaceMesh m;
  const float v[4][3] = {{1, 1, 1}, {1, -1, -1}, {-1, 1, -1}, {-1, -1, 1}};
  for (const auto& p : v) {
    const float n = std::sqrt(3.0f);
    for (int a = 0; a < 3; ++a) {
      m.vertices.push_back(p[a] + (a == 0 ? shift : 0.0f));
      m.normals.push_back(p[a] / n);
    }
  }
  m.indices = {0, 1, 2, 0, 3, 1, 0, 2, 3, 1, 3, 2};
  return m;
}

// Two tetrahedra appended into one mesh; `glue` makes the second reuse the first's vertex 0, so
// that vertex joins two separate fans (a pinch, not a manifold).
SurfaceMesh two_tetrahedra(bool glue) {
  SurfaceMesh a = tetrahedron(0), b = tetrahedron(2);
  const std::uint32_t base = std::uint32_t(a.vertex_count());
  a.vertices.insert(a.vertices.end(), b.vertices.begin(), b.vertices.end());
  a.normals.insert(a.normals.end(), b.normals.begin(), b.normals.end());
  for (std::uint32_t i : b.indices) a.indices.push_back(glue && i == 0 ? 0 : i + base);
  if (glue) {
    // Vertex base + 0 is now unused: drop it by moving the last vertex into its slot.
    const std::uint32_t last = std::uint32_t(a.vertex_count() - 1);
    for (int k = 0; k < 3; ++k) {
      a.vertices[3 * base + k] = a.vertices[3 * last + k];
      a.normals[3 * base + k] = a.normals[3 * last + k];
    }
    a.vertices.resize(3 * last);
    a.normals.resize(3 * last);
    for (auto& i : a.indices)
      if (i == last) i = base;
  }
  return a;
}

std::string problem(const SurfaceMesh& m) {
  return topology_problem(m, 1e-9);
}

TEST(MeshCheck, AcceptsClosedMeshesAndMeasuresTheirVolume) {
  EXPECT_EQ(problem(tetrahedron()), "");
  EXPECT_NEAR(enclosed_volume(tetrahedron()), 8.0 / 3.0, 1e-6);
  EXPECT_EQ(problem(two_tetrahedra(false)), "");
}

TEST(MeshCheck, NamesEachDefect) {
  auto expect_problem = [](const SurfaceMesh& m, const std::string& words) {
    const std::string p = problem(m);
    EXPECT_NE(p.find(words), std::string::npos) << "got \"" << p << "\", expected " << words;
  };
  SurfaceMesh hole = tetrahedron();
  hole.indices.resize(9);  // one face missing
  expect_problem(hole, "used by one triangle only");

  SurfaceMesh flipped = tetrahedron();
  std::swap(flipped.indices[1], flipped.indices[2]);  // one face wound the other way
  expect_problem(flipped, "used twice");

  SurfaceMesh out_of_range = tetrahedron();
  out_of_range.indices[4] = 7;
  expect_problem(out_of_range, "index out of range");

  SurfaceMesh repeated = tetrahedron();
  repeated.indices[2] = repeated.indices[1];
  expect_problem(repeated, "repeats a vertex");

  SurfaceMesh flat = tetrahedron();
  for (int a = 0; a < 3; ++a) flat.vertices[3 * 2 + a] = flat.vertices[a];  // v2 onto v0
  expect_problem(flat, "degenerate");

  SurfaceMesh nan = tetrahedron();
  nan.vertices[5] = NAN;
  expect_problem(nan, "non-finite vertex");

  SurfaceMesh long_normal = tetrahedron();
  long_normal.normals[0] *= 2;
  expect_problem(long_normal, "normal not of unit length");

  SurfaceMesh sizes = tetrahedron();
  sizes.normals.pop_back();
  expect_problem(sizes, "array sizes");

  SurfaceMesh unused = tetrahedron();
  for (int a = 0; a < 3; ++a) {
    unused.vertices.push_back(5);
    unused.normals.push_back(a == 0 ? 1.0f : 0.0f);
  }
  expect_problem(unused, "used by no triangle");

  expect_problem(two_tetrahedra(true), "more than one fan");
}

}  // namespace
}  // namespace sph
