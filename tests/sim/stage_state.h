// Everything a StageContext refers to, owned in one place, for the tests that drive the stages
// directly on small particle sets (dfsph_test.cpp, neighbour_list_test.cpp). Support radius
// 0.1 m; the caller fills the particles, the mass, the parameters and the box.
#pragma once

#include <cstdint>
#include <vector>

#include "stages.h"

namespace sph {

struct StageState {
  Particles ps;
  FluidFields fields;
  NeighbourGrid grid;
  std::vector<CandidateBuffer> buffers;
  std::vector<std::uint32_t> order;
  std::vector<Eigen::Vector3f> surface_accel;
  Kernels kernels{0.1f};
  Parameters params;
  Container box;
  WallGhosts ghosts;
  SurfaceFields surface;
  NeighbourList lists;
  std::vector<PairRecord> records;
  float mass = 0;

  // No surface tension calibration (weight 0): the tests that need it set their own.
  StageContext ctx() {
    return StageContext{.particles = ps,
                        .fields = fields,
                        .grid = grid,
                        .buffers = buffers,
                        .order = order,
                        .surface_accel = surface_accel,
                        .kernels = kernels,
                        .mass = mass,
                        .params = params,
                        .box = box,
                        .ghosts = ghosts,
                        .surface = surface,
                        .surface_weight = 0,
                        .surface_layer_length = 1,
                        .neighbours = &lists,
                        .records = &records};
  }
};

}  // namespace sph
