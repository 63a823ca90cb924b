// Moving bodies (sph/simulation.h: bodies(), add_body, remove_body, set_body_pose,
// set_body_velocity; bodies.h): ids and refusals, fluid taken out of an added body, pushed out of
// a teleported one, and kinematic bodies dragged through the pool (docs/design.md, "Solid
// bodies").
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <string>

#include "body_test_names.h"
#include "sph/simulation.h"

namespace sph {
namespace {

using body_tests::solver_name;

BodyDesc sphere_at(const Eigen::Vector3f& at, float radius, BodyKind kind = BodyKind::fixed) {
  BodyDesc b;
  b.shape = BodyShape::sphere;
  b.radius = radius;
  b.position = at;
  b.kind = kind;
  return b;
}

// A pool 0.2 m deep in a 0.5 x 0.4 x 0.24 m box.
SceneDesc pool(int particles, Solver solver) {
  SceneDesc scene = default_scene();
  scene.box_size = {0.5f, 0.4f, 0.24f};
  scene.blocks = {FluidBlock{{-0.25f, -0.2f, -0.12f}, {0.25f, 0.0f, 0.12f}, {0, 0, 0}}};
  scene.params.particle_count = particles;
  scene.params.solver = double(solver);
  return scene;
}

// Fluid particles within a sphere (box frame = world frame: these scenes do not rotate).
int inside_sphere(const Simulation& sim, const Eigen::Vector3f& centre, float radius) {
  int n = 0;
  for (const auto& x : sim.particles().position) n += (x - centre).norm() < radius ? 1 : 0;
  return n;
}

template <class F>
std::string error_of(F&& f) {
  try {
    f();
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

TEST(BodyApi, IdsFollowTheSceneAndAddedBodiesTakeTheNext) {
  SceneDesc scene = pool(1500, Solver::dfsph);
  scene.bodies = {sphere_at({-0.15f, 0.1f, 0}, 0.04f), sphere_at({0.15f, 0.1f, 0}, 0.04f)};
  Simulation sim(scene);
  ASSERT_EQ(sim.bodies().size(), 2u);
  EXPECT_EQ(sim.bodies()[0].id, 1u);
  EXPECT_EQ(sim.bodies()[1].id, 2u);
  EXPECT_EQ(sim.bodies()[1].position, scene.bodies[1].position);
  const std::uint32_t added = sim.add_body(sphere_at({0, 0.1f, 0}, 0.03f, BodyKind::kinematic));
  EXPECT_EQ(added, 3u);
  EXPECT_EQ(sim.body_forces().size(), 3u);
  sim.remove_body(2);
  ASSERT_EQ(sim.bodies().size(), 2u);
  EXPECT_EQ(sim.bodies()[0].id, 1u);
  EXPECT_EQ(sim.bodies()[1].id, 3u);
  EXPECT_EQ(sim.body_forces().size(), 2u);
  EXPECT_EQ(sim.add_body(sphere_at({0.15f, 0.1f, 0}, 0.03f)), 4u);  // never reused
  sim.step();
  EXPECT_EQ(sim.body_forces().size(), 3u);
  sim.restart();  // back to the scene's bodies
  ASSERT_EQ(sim.bodies().size(), 2u);
  EXPECT_EQ(sim.bodies()[1].id, 2u);
  EXPECT_EQ(sim.add_body(sphere_at({0, 0.1f, 0}, 0.03f)), 3u);
}

TEST(BodyApi, BadValuesAreRefusedAndChangeNothing) {
  SceneDesc scene = pool(1500, Solver::dfsph);
  scene.bodies = {sphere_at({-0.15f, 0.1f, 0}, 0.04f),
                  sphere_at({0.15f, 0.1f, 0}, 0.04f, BodyKind::kinematic)};
  Simulation sim(scene);
  const auto before = sim.bodies();
  const std::size_t fluid = sim.particles().size();
  const auto same = [&] {
    const auto now = sim.bodies();
    if (now.size() != before.size()) return false;
    for (std::size_t b = 0; b < now.size(); ++b)
      if (now[b].id != before[b].id || now[b].position != before[b].position ||
          !now[b].orientation.isApprox(before[b].orientation) ||
          now[b].velocity != before[b].velocity)
        return false;
    return sim.particles().size() == fluid && sim.body_forces().size() == now.size();
  };
  const float nan = std::nanf("");
  EXPECT_NE(error_of([&] { sim.remove_body(99); }).find("99"), std::string::npos);
  EXPECT_NE(error_of([&] {
              sim.set_body_pose(7, {0, 0, 0}, Eigen::Quaternionf::Identity());
            }).find("body 7"),
            std::string::npos);
  EXPECT_NE(error_of([&] {
              sim.set_body_velocity(0, {0, 0, 0}, {0, 0, 0});
            }).find("body 0"),
            std::string::npos);
  EXPECT_NE(error_of([&] {
              sim.set_body_pose(1, {nan, 0, 0}, Eigen::Quaternionf::Identity());
            }).find("position"),
            std::string::npos);
  EXPECT_NE(error_of([&] {
              sim.set_body_pose(1, {0, 0, 0}, Eigen::Quaternionf(nan, 0, 0, 0));
            }).find("orientation"),
            std::string::npos);
  EXPECT_NE(error_of([&] {
              sim.set_body_pose(1, {0.23f, 0, 0}, Eigen::Quaternionf::Identity());
            }).find("outside the box"),
            std::string::npos);
  EXPECT_NE(error_of([&] {
              sim.set_body_velocity(2, {0, nan, 0}, {0, 0, 0});
            }).find("finite"),
            std::string::npos);
  EXPECT_NE(error_of([&] {
              sim.set_body_velocity(2, {0, 0, 0}, {0, 0, std::numeric_limits<float>::infinity()});
            }).find("finite"),
            std::string::npos);
  EXPECT_NE(error_of([&] {
              sim.set_body_velocity(1, {1, 0, 0}, {0, 0, 0});
            }).find("static"),
            std::string::npos);
  for (const float density : {0.0f, -500.0f, nan}) {
    BodyDesc b = sphere_at({0, 0.1f, 0}, 0.03f);
    b.density = density;
    EXPECT_NE(error_of([&] { sim.add_body(b); }).find("density"), std::string::npos) << density;
  }
  EXPECT_NE(error_of([&] {
              sim.add_body(sphere_at({0, 0.1f, 0}, 0));
            }).find("radius"),
            std::string::npos);
  EXPECT_NE(error_of([&] {
              sim.add_body(sphere_at({0, 0.19f, 0}, 0.03f));
            }).find("outside the box"),
            std::string::npos);
  BodyDesc b = sphere_at({0, 0.1f, 0}, 0.03f, BodyKind::kinematic);
  b.velocity = {nan, 0, 0};
  EXPECT_NE(error_of([&] { sim.add_body(b); }).find("finite"), std::string::npos);
  EXPECT_TRUE(same());
  // A body filling the whole of the fluid is refused too.
  BodyDesc huge;
  huge.shape = BodyShape::box;
  huge.half_extents = {0.25f, 0.1f, 0.12f};
  huge.position = {0, -0.1f, 0};
  EXPECT_NE(error_of([&] { sim.add_body(huge); }).find("all the fluid"), std::string::npos);
  EXPECT_TRUE(same());
  EXPECT_EQ(sim.add_body(sphere_at({0, 0.1f, 0}, 0.03f)), 3u);
}

class BodyMoves : public ::testing::TestWithParam<Solver> {};

// A sphere added in the pool takes the place of the fluid inside it (removed and counted: about
// its volume in particles); one teleported into the pool pushes the fluid out at once; neither
// leaves a fluid particle inside over the following steps.
TEST_P(BodyMoves, AddedAndTeleportedBodiesLeaveNoFluidInside) {
  Simulation sim(pool(2500, GetParam()));
  const float d = sim.spacing();
  for (int i = 0; i < 5; ++i) sim.step();
  const std::size_t fluid = sim.particles().size();
  const Eigen::Vector3f at(0.1f, -0.1f, 0);
  const float r = 0.06f;
  const int expected = inside_sphere(sim, at, r);
  const std::uint32_t id = sim.add_body(sphere_at(at, r));
  EXPECT_EQ(int(sim.fluid_removed_by_last_add()), expected);
  EXPECT_NEAR(double(expected), 4.18879 * r * r * r / (d * d * d), 0.2 * expected);
  EXPECT_EQ(sim.particles().size(), fluid - std::size_t(expected));
  EXPECT_EQ(inside_sphere(sim, at, r), 0);
  for (int i = 0; i < 10; ++i) ASSERT_EQ(sim.step().body_inside, 0);
  // Teleported to the other side of the pool: the fluid there is pushed out, none removed.
  const std::size_t before = sim.particles().size();
  const Eigen::Vector3f there(-0.1f, -0.1f, 0);
  const int covered = inside_sphere(sim, there, r);
  ASSERT_GT(covered, 20);
  sim.set_body_pose(id, there, Eigen::Quaternionf::Identity());
  EXPECT_EQ(sim.particles().size(), before);
  EXPECT_EQ(inside_sphere(sim, there, r), 0);
  const StepStats& first = sim.step();
  EXPECT_GE(first.body_corrections, covered);
  EXPECT_EQ(first.body_inside, 0);
  for (int i = 0; i < 20; ++i) {
    const StepStats& s = sim.step();
    ASSERT_EQ(s.body_inside, 0) << "step " << i;
    ASSERT_EQ(s.particles_outside, 0);
  }
  std::printf("%s: %d removed by the add, %d pushed out by the teleport\n", solver_name(GetParam()),
              expected, covered);
}

// A kinematic sphere dragged at 1.5 m/s through the pool: after every step no fluid particle is
// inside it, the density stays bounded, and the fluid takes momentum in the direction of motion,
// the fluid just in front of the sphere moving with it. No-slip walls and body, as the shipped
// stirred_pool has them (free slip: the fluid took 0.18 of the displaced water's momentum under
// DFSPH, the sphere pushing it by its pressure alone).
TEST_P(BodyMoves, KinematicSphereDraggedFastThroughThePool) {
  const Solver solver = GetParam();
  SceneDesc scene = pool(2500, solver);
  scene.params.wall_slip = 0;
  const float r = 0.05f, speed = 1.5f;
  scene.bodies = {sphere_at({-0.16f, -0.1f, 0}, r, BodyKind::kinematic)};
  scene.bodies[0].velocity = {speed, 0, 0};
  Simulation sim(scene);
  const double m = sim.particle_mass(), rho0 = scene.params.rest_density;
  double density_max = 0, momentum = 0, ahead_speed = 0;
  int steps = 0;
  while (sim.time() < 0.16) {
    const StepStats& s = sim.step();
    ASSERT_EQ(s.body_inside, 0) << "at t = " << sim.time();
    ASSERT_EQ(s.particles_outside, 0);
    density_max = std::max(density_max, s.density_error_max);
    ++steps;
  }
  const BodyState body = sim.bodies()[0];
  EXPECT_NEAR(body.position.x(), -0.16f + speed * float(sim.time()), 1e-3f);
  const Particles& ps = sim.particles();
  int ahead = 0;
  for (std::size_t i = 0; i < ps.size(); ++i) {
    momentum += m * ps.velocity[i].x();
    const Eigen::Vector3f rel = ps.position[i] - body.position;
    if (rel.x() > r && rel.x() < r + 0.04f && std::hypot(rel.y(), rel.z()) < 0.6f * r) {
      ahead_speed += ps.velocity[i].x();
      ++ahead;
    }
  }
  ASSERT_GT(ahead, 3);
  ahead_speed /= ahead;
  const double displaced = rho0 * 4.18879 * r * r * r;
  std::printf(
      "%s: %d steps, density error max %.3f, fluid momentum %.3f kg m/s (%.2f of the "
      "displaced water's at the sphere's speed), fluid ahead at %.2f m/s\n",
      solver_name(solver), steps, density_max, momentum, momentum / (displaced * speed),
      ahead_speed);
  EXPECT_GT(momentum, 0.3 * displaced * speed);
  EXPECT_GT(ahead_speed, 0.3 * speed);
  EXPECT_LT(density_max, 0.1);  // measured 0.015 (Müller), 0.022 (DFSPH)
}

// A kinematic body reflects from the walls: it never reaches outside the box, and its velocity's
// component into the wall is reversed.
TEST(BodyApi, KinematicBodyReflectsFromTheWalls) {
  SceneDesc scene = pool(1500, Solver::dfsph);
  scene.bodies = {sphere_at({0.15f, 0.12f, 0}, 0.04f, BodyKind::kinematic)};
  scene.bodies[0].velocity = {2, 0, 0};
  Simulation sim(scene);
  bool reflected = false;
  while (sim.time() < 0.1) {
    sim.step();
    const BodyState b = sim.bodies()[0];
    ASSERT_LE(b.position.x() + 0.04f, 0.25f + 1e-5f);
    reflected |= b.velocity.x() < 0;
  }
  EXPECT_TRUE(reflected);
  EXPECT_FLOAT_EQ(sim.bodies()[0].velocity.x(), -2.0f);
  EXPECT_LT(sim.bodies()[0].position.x(), 0.2f);
}

INSTANTIATE_TEST_SUITE_P(Solvers, BodyMoves, body_tests::both_solvers(),
                         body_tests::solver_param_name);

}  // namespace
}  // namespace sph
