// Shared by the bodies' tests (tests/sim/bodies_*_test.cpp): a solver's name for messages and
// the parameterised tests' names, both solvers as the parameters, whether the VERBOSE
// environment variable asks for the per-step output, and a cube mesh.
#pragma once

#include <gtest/gtest.h>

#include <cstdlib>
#include <memory>
#include <string>

#include "sph/mesh_io.h"
#include "sph/parameters.h"
#include "sph/scene.h"

namespace sph::body_tests {

inline const char* solver_name(Solver s) {
  return s == Solver::dfsph ? "dfsph" : "mueller2003";
}

// INSTANTIATE_TEST_SUITE_P(Solvers, Suite, both_solvers(), solver_param_name): each test once
// per solver, named by it.
inline auto both_solvers() {
  return ::testing::Values(Solver::mueller2003, Solver::dfsph);
}
inline std::string solver_param_name(const ::testing::TestParamInfo<Solver>& info) {
  return solver_name(info.param);
}

inline bool verbose() {
  return std::getenv("VERBOSE") != nullptr;
}

// A closed cube mesh of half size 1 about (ox, 0, 0), outward wound: its centre of mass is off
// the origin unless ox = 0.
inline std::shared_ptr<const TriangleMesh> cube_mesh(float ox) {
  auto mesh = std::make_shared<TriangleMesh>();
  for (int c = 0; c < 8; ++c)
    mesh->vertices.push_back(
        {ox + (c & 1 ? 1.0f : -1.0f), c & 2 ? 1.0f : -1.0f, c & 4 ? 1.0f : -1.0f});
  // Two outward triangles per face.
  mesh->triangles = {{0, 2, 3}, {0, 3, 1}, {4, 5, 7}, {4, 7, 6}, {0, 1, 5}, {0, 5, 4},
                     {2, 6, 7}, {2, 7, 3}, {0, 4, 6}, {0, 6, 2}, {1, 3, 7}, {1, 7, 5}};
  check_closed(*mesh, "cube");
  return mesh;
}

}  // namespace sph::body_tests
