// Shared by the bodies' tests (tests/sim/bodies_*_test.cpp): a solver's name for messages and
// the parameterised tests' names, both solvers as the parameters, and whether the VERBOSE
// environment variable asks for the per-step output.
#pragma once

#include <gtest/gtest.h>

#include <cstdlib>
#include <string>

#include "sph/parameters.h"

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

}  // namespace sph::body_tests
