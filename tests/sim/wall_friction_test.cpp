// The walls' friction (the parameter wall_slip, wall_ghosts.h): fluid sliding along the floor at
// a uniform speed U feels no viscous force from free-slip walls (their images slide with it) and,
// at no slip, the force of images sliding the other way at -U, which the test sums directly from
// the viscosity kernel: a_i = mu sum_j m (v_j - v_i) / (rho_i rho_j) lap W_visc(|x_i - x_j'|), x_j'
// the floor's mirror image of particle j (Morris, Fox & Zhu 1997: the no-slip wall by images);
// and a body's surface the same way (BodyFriction).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <string>

#include "kernels.h"
#include "sph/simulation.h"

namespace sph {
namespace {

struct Sliding {
  double mean_ax = 0, mean_expected = 0, worst_relative = 0;
  int count = 0;
};

// A box full of fluid on the lattice, no gravity, one tiny step (so that the accelerations and
// forces read are those of the state set).
SceneDesc sliding_scene(double slip, double mu) {
  SceneDesc s = default_scene();
  s.name = "sliding";
  s.box_size = {0.4f, 0.2f, 0.2f};
  s.blocks = {FluidBlock{{-0.2f, -0.1f, -0.1f}, {0.2f, 0.1f, 0.1f}, {0, 0, 0}}};
  s.params.particle_count = 2000;  // 20 x 10 x 10
  s.params.gravity = 0;
  s.params.surface_tension = 0;
  s.params.viscosity = mu;
  s.params.wall_slip = slip;
  s.params.time_step = 1e-5;
  s.params.adaptive_time_step = 0;
  return s;
}

// The fluid sliding along +x at U: the particles within h of the floor and more than h from the
// other walls.
Sliding slide_along_floor(double slip, double mu) {
  Simulation sim(sliding_scene(slip, mu));
  const float U = 0.5f;
  Particles& p = sim.particles_mutable();
  for (auto& v : p.velocity) v = {U, 0, 0};
  sim.step();
  const Particles& q = sim.particles();
  const float h = sim.support_radius(), m = sim.particle_mass();
  const ViscosityKernel lap(h);
  const float floor_y = -0.1f;
  Sliding out;
  for (std::size_t i = 0; i < q.size(); ++i) {
    const Eigen::Vector3f xi = q.position[i];
    if (xi.y() > floor_y + h || std::abs(xi.x()) > 0.2f - h || std::abs(xi.z()) > 0.1f - h)
      continue;
    double expected = 0;
    for (std::size_t j = 0; j < q.size(); ++j) {
      const Eigen::Vector3f image(q.position[j].x(), 2 * floor_y - q.position[j].y(),
                                  q.position[j].z());
      const float r = (xi - image).norm();
      if (r >= h) continue;
      const double vx_image = (2 * slip - 1) * double(q.velocity[j].x());
      expected += mu * m * (vx_image - q.velocity[i].x()) / (double(q.density[i]) * q.density[j]) *
                  lap.laplacian(r);
    }
    const double ax = q.accel[i].x();
    out.mean_ax += ax;
    out.mean_expected += expected;
    if (expected != 0)
      out.worst_relative = std::max(out.worst_relative, std::abs(ax / expected - 1));
    ++out.count;
  }
  out.mean_ax /= out.count;
  out.mean_expected /= out.count;
  return out;
}

TEST(WallFriction, FreeSlipWallsDoNotDragSlidingFluid) {
  const Sliding free = slide_along_floor(1.0, 1.0);
  ASSERT_GT(free.count, 20);
  EXPECT_LT(std::abs(free.mean_expected), 1e-6);  // the images slide with the fluid
  // Only what the pressure of the lattice gives along x, which its symmetry cancels.
  EXPECT_LT(std::abs(free.mean_ax), 1e-3) << "mean a_x " << free.mean_ax;
}

TEST(WallFriction, NoSlipWallsDragSlidingFluidByTheImagesViscosity) {
  const Sliding stuck = slide_along_floor(0.0, 1.0);
  ASSERT_GT(stuck.count, 20);
  ASSERT_LT(stuck.mean_expected, -1.0) << "the case drags nothing: it tests nothing";
  EXPECT_NEAR(stuck.mean_ax / stuck.mean_expected, 1.0, 0.02)
      << "mean a_x " << stuck.mean_ax << " against " << stuck.mean_expected;
  EXPECT_LT(stuck.worst_relative, 0.05);
  // Half slip: images at 0, half the drag.
  const Sliding half = slide_along_floor(0.5, 1.0);
  EXPECT_NEAR(half.mean_ax / stuck.mean_ax, 0.5, 0.02);
}

// The same friction at a body's surface (bodies.h: Bodies::friction_velocities): fluid sliding
// at U past a fixed plate across the middle of the box pulls the plate along +x by the viscous
// pairs with its boundary particles, whose velocity the viscosity sees is the body's plus
// (2 slip - 1) times the fluid's tangential velocity there: the drag goes as 1 - slip, twice at no
// slip what the body's own velocity alone gave (slip 0.5), none at free slip but at the plate's
// two ends, where the fluid runs into the surface and its normal velocity is the body's at any
// slip. Measured: 5.41 N (Müller) and 6.13 N (DFSPH) at no slip, 0.512 of it at half slip, 0.025
// at free slip. The plate's pressure force along x is what the lattice's symmetry cancels. One
// tiny step, as above.
double plate_drag(double slip, Solver solver) {
  SceneDesc s = sliding_scene(slip, 1.0);
  s.params.solver = double(solver);
  BodyDesc plate;
  plate.shape = BodyShape::box;
  plate.half_extents = {0.19f, 0.02f, 0.09f};
  s.bodies = {plate};
  Simulation sim(s);
  for (auto& v : sim.particles_mutable().velocity) v = {0.5f, 0, 0};
  sim.step();
  return sim.body_forces()[0].force.x();
}

class BodyFriction : public ::testing::TestWithParam<Solver> {};

TEST_P(BodyFriction, APlateDragsSlidingFluidAsTheWallsDo) {
  const double stuck = plate_drag(0.0, GetParam());
  const double half = plate_drag(0.5, GetParam());
  const double free = plate_drag(1.0, GetParam());
  std::printf("plate's drag: %.5f N at no slip, %.5f at half slip, %.2e at free slip\n", stuck,
              half, free);
  ASSERT_GT(stuck, 1e-3) << "the fluid does not pull the plate along: the case tests nothing";
  EXPECT_NEAR(half / stuck, 0.5, 0.02);
  EXPECT_LT(std::abs(free), 0.04 * stuck);
}

INSTANTIATE_TEST_SUITE_P(Solvers, BodyFriction,
                         ::testing::Values(Solver::mueller2003, Solver::dfsph),
                         [](const ::testing::TestParamInfo<Solver>& info) {
                           return std::string(info.param == Solver::dfsph ? "dfsph"
                                                                          : "mueller2003");
                         });

}  // namespace
}  // namespace sph
