// Contacts between bodies (bodies.h: Bodies::contacts; docs/design.md, "Moving bodies"): a
// dynamic box dropped onto a static one, two dynamic bodies stacked and colliding, first as rigid
// bodies alone (Bodies::advance without fluid, so the answers are known), then in the water under
// both solvers. The bodies' overlap is measured here independently of the contact code: points
// on each body's surface (a grid on a box's faces, a spiral on a sphere) by the other's signed
// distance.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <numbers>
#include <string>
#include <vector>

#include "bodies.h"
#include "body_test_names.h"
#include "container.h"
#include "sph/simulation.h"

namespace sph {
namespace {

using body_tests::solver_name;

using body_tests::verbose;

BodyDesc box_body(const Eigen::Vector3f& at, const Eigen::Vector3f& half, BodyKind kind,
                  float density = 0) {
  BodyDesc b;
  b.shape = BodyShape::box;
  b.kind = kind;
  b.half_extents = half;
  b.position = at;
  if (kind == BodyKind::dynamic) b.density = density;
  return b;
}

BodyDesc sphere_body(const Eigen::Vector3f& at, float radius, float density) {
  BodyDesc b;
  b.shape = BodyShape::sphere;
  b.kind = BodyKind::dynamic;
  b.radius = radius;
  b.position = at;
  b.density = density;
  return b;
}

// Points on the surface of a box or sphere in its own frame: a 9 x 9 grid on each face of a box,
// 400 points on a Fibonacci spiral over a sphere.
std::vector<Eigen::Vector3f> surface_samples(const BodyDesc& d) {
  std::vector<Eigen::Vector3f> out;
  if (d.shape == BodyShape::sphere) {
    const int n = 400;
    const float golden = float(std::numbers::pi * (3 - std::sqrt(5.0)));
    for (int k = 0; k < n; ++k) {
      const float y = 1 - 2 * (float(k) + 0.5f) / float(n), r = std::sqrt(1 - y * y);
      out.push_back(
          d.scale * d.radius *
          Eigen::Vector3f(r * std::cos(golden * float(k)), y, r * std::sin(golden * float(k))));
    }
    return out;
  }
  const Eigen::Vector3f h = d.scale * d.half_extents;
  for (int a = 0; a < 3; ++a)
    for (const float side : {-1.0f, 1.0f})
      for (int i = 0; i <= 8; ++i)
        for (int j = 0; j <= 8; ++j) {
          Eigen::Vector3f p;
          p[a] = side * h[a];
          p[(a + 1) % 3] = (float(i) / 4 - 1) * h[(a + 1) % 3];
          p[(a + 2) % 3] = (float(j) / 4 - 1) * h[(a + 2) % 3];
          out.push_back(p);
        }
  return out;
}

Eigen::Vector3f box_frame(const BodyState& s, const Eigen::Vector3f& local) {
  return s.position + s.orientation * local;
}

// How deep body a's surface points reach into body b, and b's into a, m (0: apart or touching).
double overlap(const BodyState& a, const BodyState& b) {
  double deepest = 0;
  for (int pass = 0; pass < 2; ++pass) {
    const BodyState& from = pass ? b : a;
    const BodyState& into = pass ? a : b;
    const BodyGeometry g(into.desc, 0);
    for (const Eigen::Vector3f& p : surface_samples(from.desc)) {
      const Eigen::Vector3f l = into.orientation.conjugate() * (box_frame(from, p) - into.position);
      deepest = std::max(deepest, double(-g.distance(l)));
    }
  }
  return deepest;
}

// How far a body's surface points reach beyond the box's walls, m.
double beyond_walls(const BodyState& s, const Eigen::Vector3f& half) {
  double deepest = 0;
  for (const Eigen::Vector3f& p : surface_samples(s.desc))
    deepest = std::max(deepest, double((box_frame(s, p).cwiseAbs() - half).maxCoeff()));
  return deepest;
}

// The lowest surface point of a body, m.
double lowest(const BodyState& s) {
  double low = 1e9;
  for (const Eigen::Vector3f& p : surface_samples(s.desc))
    low = std::min(low, double(box_frame(s, p).y()));
  return low;
}

bool finite(const BodyState& s) {
  return s.position.allFinite() && s.orientation.coeffs().allFinite() && s.velocity.allFinite() &&
         s.angular_velocity.allFinite();
}

// The angle of a body's turn from the identity, rad.
double turned(const BodyState& s) {
  return 2 * std::asin(std::min(1.0f, s.orientation.vec().norm()));
}

// The overlaps of a run, per step: the deepest between any two bodies and beyond any wall.
struct Overlaps {
  double bodies = 0, walls = 0;
  void add(const std::vector<BodyState>& states, const Eigen::Vector3f& half) {
    for (std::size_t a = 0; a < states.size(); ++a) {
      walls = std::max(walls, beyond_walls(states[a], half));
      for (std::size_t b = a + 1; b < states.size(); ++b)
        bodies = std::max(bodies, overlap(states[a], states[b]));
    }
  }
};

// The rigid bodies of a scene alone: Bodies::advance with no fluid force, in the still box, at
// the lattice spacing `cell` (the contact points are the outer boundary particles).
struct RigidBodies {
  Bodies bodies;
  Container box;
  float gravity;
  RigidBodies(const SceneDesc& scene, float cell, float g) : gravity(g) {
    bodies.build(scene, Eigen::Vector3f::Constant(cell), 2 * cell);
    box.half_size = 0.5f * scene.box_size;
    box.restitution = 0.3f;
  }
  void step(float dt) { bodies.advance(dt, box, box, gravity); }
};

SceneDesc empty_box(const Eigen::Vector3f& size) {
  SceneDesc scene = default_scene();
  scene.box_size = size;
  return scene;
}

// Sub-step of the rigid-body runs, s; g = 9.81 m/s^2. A body falling at v moves v dt a sub-step
// before its contacts put it back: the overlap a run may show (after the contacts of a step,
// measured before the next) is bounded by that motion at the fastest impact, 1.4 m/s x 1 ms =
// 1.4 mm here, and these tests hold it to 1 mm (a twentieth of the lattice spacing 0.02 m).
constexpr float kDt = 1e-3f;
constexpr double kOverlapBound = 1e-3;

// A box of 0.1 m dropped 0.1 m onto a static box of 0.2 m on the floor, off its centre but with
// its centre of mass over the top face: it stops on the top face, upright, and stays there.
TEST(BodyContact, DynamicBoxDroppedOntoAStaticBoxComesToRestOnIt) {
  SceneDesc scene = empty_box({0.5f, 0.5f, 0.5f});
  scene.bodies = {box_body({0, -0.15f, 0}, {0.1f, 0.1f, 0.1f}, BodyKind::fixed),
                  box_body({0.03f, 0.1f, 0.01f}, {0.05f, 0.05f, 0.05f}, BodyKind::dynamic, 800)};
  RigidBodies world(scene, 0.02f, 9.81f);
  Overlaps most;
  for (int k = 0; k < 1500; ++k) {
    world.step(kDt);
    const auto s = world.bodies.states();
    ASSERT_TRUE(finite(s[1])) << "step " << k;
    most.add(s, 0.5f * scene.box_size);
  }
  const BodyState top = world.bodies.states()[1];
  std::printf(
      "box on box: deepest overlap %.2e m, beyond walls %.2e m; rests at %.5f m (-0.05), "
      "speed %.2e m/s, turned %.2e rad\n",
      most.bodies, most.walls, lowest(top), top.velocity.norm(), turned(top));
  EXPECT_LT(most.bodies, kOverlapBound);
  EXPECT_LT(most.walls, kOverlapBound);
  EXPECT_NEAR(lowest(top), -0.05, kOverlapBound);  // on the static box's top face
  EXPECT_LT(top.velocity.norm(), 1e-3);
  EXPECT_LT(top.angular_velocity.norm(), 1e-2);
  EXPECT_LT(turned(top), 0.01);
  EXPECT_NEAR(top.position.x(), 0.03, 0.005);  // it landed flat: no slide off
}

// A dynamic box of 0.12 m dropped onto two thin static pillars (0.016 m square) under the outer
// band of its bottom face, 0.05 m either side of its centre: it rests on them, never sinking
// into them. The contact points must cover a face up to its edges (Bodies::add).
TEST(BodyContact, DynamicBoxRestsOnTwoThinPillars) {
  SceneDesc scene = empty_box({0.5f, 0.5f, 0.5f});
  scene.bodies = {box_body({-0.05f, -0.15f, 0}, {0.008f, 0.1f, 0.008f}, BodyKind::fixed),
                  box_body({0.05f, -0.15f, 0}, {0.008f, 0.1f, 0.008f}, BodyKind::fixed),
                  box_body({0, 0.0f, 0}, {0.06f, 0.03f, 0.06f}, BodyKind::dynamic, 800)};
  RigidBodies world(scene, 0.02f, 9.81f);
  Overlaps most;
  Eigen::Vector3f halfway{0, 0, 0};
  for (int k = 0; k < 1000; ++k) {
    world.step(kDt);
    const auto s = world.bodies.states();
    ASSERT_TRUE(finite(s[2])) << "step " << k;
    most.add(s, 0.5f * scene.box_size);
    if (k == 499) halfway = s[2].position;
  }
  const BodyState top = world.bodies.states()[2];
  // It stands on them, held at both (one impulse per pair at the centroid of the points inside
  // rocked it between the two and let it creep 2 mm over the last 0.5 s).
  const double moved = (top.position - halfway).norm();
  std::printf(
      "box on pillars: deepest overlap %.2e m; rests at %.5f m (-0.05), moved %.2e m "
      "over the last 0.5 s, speed %.2e m/s\n",
      most.bodies, lowest(top), moved, top.velocity.norm());
  EXPECT_LT(most.bodies, kOverlapBound);
  EXPECT_NEAR(lowest(top), -0.05, kOverlapBound);
  EXPECT_LT(moved, 1e-4);
  EXPECT_LT(top.velocity.norm(), 1e-3);
  EXPECT_LT(turned(top), 0.01);
}

// Two dynamic boxes, the lighter below: the heavier dropped onto it, `offset` m off its centre.
// Both come to rest, stacked on the floor, upright, neither in the other nor in the floor.
struct Stack {
  Overlaps most;
  std::vector<BodyState> end;
};

Stack stack_two_boxes(float offset) {
  SceneDesc scene = empty_box({0.5f, 0.5f, 0.5f});
  scene.bodies = {box_body({0, -0.17f, 0}, {0.08f, 0.08f, 0.08f}, BodyKind::dynamic, 600),
                  box_body({offset, 0.05f, 0}, {0.05f, 0.05f, 0.05f}, BodyKind::dynamic, 2500)};
  RigidBodies world(scene, 0.02f, 9.81f);
  Stack out;
  for (int k = 0; k < 2000; ++k) {
    world.step(kDt);
    const auto s = world.bodies.states();
    for (const BodyState& b : s)
      if (!finite(b)) {
        ADD_FAILURE() << "non-finite state at step " << k;
        return out;
      }
    out.most.add(s, 0.5f * scene.box_size);
    if (verbose() && k % 50 == 0)
      std::printf("%d: y %.5f %.5f v %.2e %.2e %.2e / %.2e %.2e %.2e w %.2e %.2e\n", k,
                  lowest(s[0]), lowest(s[1]), s[0].velocity.x(), s[0].velocity.y(),
                  s[0].velocity.z(), s[1].velocity.x(), s[1].velocity.y(), s[1].velocity.z(),
                  s[0].angular_velocity.norm(), s[1].angular_velocity.norm());
  }
  out.end = world.bodies.states();
  const auto& e = out.end;
  std::printf(
      "stack, top %.3f m off centre: deepest overlap %.2e m, beyond walls %.2e m; bottom "
      "at %.5f (-0.25), top at %.5f (-0.09); speeds %.2e, %.2e m/s, spins %.2e, %.2e "
      "rad/s\n",
      offset, out.most.bodies, out.most.walls, lowest(e[0]), lowest(e[1]), e[0].velocity.norm(),
      e[1].velocity.norm(), e[0].angular_velocity.norm(), e[1].angular_velocity.norm());
  EXPECT_LT(out.most.bodies, kOverlapBound);
  EXPECT_LT(out.most.walls, kOverlapBound);
  EXPECT_NEAR(lowest(e[0]), -0.25, kOverlapBound);
  EXPECT_NEAR(lowest(e[1]), -0.09, 2 * kOverlapBound);
  for (const BodyState& b : e) EXPECT_LT(turned(b), 0.01);
  return out;
}

// Centred, the stack is at rest: without the passes over all contacts and the bottom-up one
// (Bodies::advance) both boxes kept the lower one's push into the floor, g dt = 0.01 m/s, as a
// velocity after every step.
TEST(BodyContact, TwoDynamicBoxesStackOnTheFloorAndRest) {
  const Stack s = stack_two_boxes(0);
  for (const BodyState& b : s.end) {
    EXPECT_LT(b.velocity.norm(), 1e-4);
    EXPECT_LT(b.angular_velocity.norm(), 1e-3);
  }
}

// Off centre (the upper box's centre of mass 0.02 m from the lower's, well over its top face),
// the stack comes to rest: each touching pair is held at the corners of its support
// (Bodies::contact_velocities); one impulse per pair at the centroid of the points inside could
// not balance the off-centre load, and the pair rocked and crept sideways at about 1 mm/s.
TEST(BodyContact, OffCentreStackComesToRest) {
  const Stack s = stack_two_boxes(-0.02f);
  for (const BodyState& b : s.end) {
    EXPECT_LT(b.velocity.norm(), 1e-4);
    EXPECT_LT(b.angular_velocity.norm(), 1e-3);
  }
}

// A box of 0.1 m set down at rest on a static box of 0.2 m, its centre 0.035 m off the other's
// (0.015 m inside the edge): over 1 s it neither creeps nor tips nor turns. A creep of 1e-4 m/s
// would move it 1e-4 m.
TEST(BodyContact, OffCentreBoxOnABoxStaysPut) {
  SceneDesc scene = empty_box({0.5f, 0.5f, 0.5f});
  scene.bodies = {box_body({0, -0.15f, 0}, {0.1f, 0.1f, 0.1f}, BodyKind::fixed),
                  box_body({0.085f, 0.0f, 0.02f}, {0.05f, 0.05f, 0.05f}, BodyKind::dynamic, 800)};
  RigidBodies world(scene, 0.02f, 9.81f);
  const Eigen::Vector3f start = world.bodies.states()[1].position;
  Overlaps most;
  for (int k = 0; k < 1000; ++k) {
    world.step(kDt);
    const auto s = world.bodies.states();
    ASSERT_TRUE(finite(s[1])) << "step " << k;
    most.add(s, 0.5f * scene.box_size);
  }
  const BodyState top = world.bodies.states()[1];
  const double drift = (top.position - start).norm();
  std::printf(
      "off-centre box on box: moved %.2e m over 1 s, deepest overlap %.2e m, speed %.2e m/s, "
      "turned %.2e rad\n",
      drift, most.bodies, top.velocity.norm(), turned(top));
  EXPECT_LT(drift, 1e-4);
  EXPECT_LT(most.bodies, kOverlapBound);
  EXPECT_LT(top.velocity.norm(), 1e-4);
  EXPECT_LT(turned(top), 1e-3);
}

// Without gravity, two dynamic spheres of unequal mass meet head on: the contact's impulses are
// equal and opposite (the momentum stays), they part with the restitution's share of their
// approach speed (e = 0.3, the walls' default), and never overlap beyond the bound.
TEST(BodyContact, TwoDynamicSpheresCollideHeadOnKeepingTheirMomentum) {
  SceneDesc scene = empty_box({0.6f, 0.4f, 0.4f});
  scene.bodies = {sphere_body({-0.1f, 0, 0}, 0.05f, 1000), sphere_body({0.1f, 0, 0}, 0.04f, 3000)};
  scene.bodies[0].velocity = {0.6f, 0, 0};
  scene.bodies[1].velocity = {-0.4f, 0, 0};
  RigidBodies world(scene, 0.02f, 0);
  const double m0 = 1000 * 4.0 / 3 * std::numbers::pi * 0.05 * 0.05 * 0.05;
  const double m1 = 3000 * 4.0 / 3 * std::numbers::pi * 0.04 * 0.04 * 0.04;
  const auto momentum = [&](const std::vector<BodyState>& s) {
    return Eigen::Vector3d(m0 * s[0].velocity.cast<double>() + m1 * s[1].velocity.cast<double>());
  };
  const Eigen::Vector3d start = momentum(world.bodies.states());
  Overlaps most;
  double drift = 0;
  for (int k = 0; k < 200; ++k) {  // they meet after about 0.1 s and part before the walls
    world.step(kDt);
    const auto s = world.bodies.states();
    ASSERT_TRUE(finite(s[0]) && finite(s[1])) << "step " << k;
    most.add(s, 0.5f * scene.box_size);
    drift = std::max(drift, (momentum(s) - start).norm());
  }
  const auto s = world.bodies.states();
  const double parting = s[1].velocity.x() - s[0].velocity.x();
  std::printf(
      "spheres: deepest overlap %.2e m; momentum %.4f, drift %.2e kg m/s; parting "
      "speed %.4f m/s (0.3 of 1.0); sideways %.2e m/s, spin %.2e rad/s\n",
      most.bodies, start.x(), drift, parting, s[0].velocity.tail<2>().norm(),
      s[0].angular_velocity.norm() + s[1].angular_velocity.norm());
  EXPECT_LT(most.bodies, kOverlapBound);
  EXPECT_LT(drift, 1e-5 * start.norm() + 1e-7);
  EXPECT_NEAR(parting, 0.3, 0.03);
  EXPECT_LT(s[0].velocity.tail<2>().norm(), 1e-3);  // head on: no sideways push, no spin
  EXPECT_LT(s[0].angular_velocity.norm() + s[1].angular_velocity.norm(), 1e-2);
}

// In the water, under both solvers: a heavy box sinks onto a static box standing on the floor,
// and a second heavy box onto a dynamic one resting on the floor. Every body comes to rest, no
// body reaches into another or a wall beyond the bound, no fluid is inside any, nothing is
// non-finite.
class BodyContactInWater : public ::testing::TestWithParam<Solver> {};

// A tank 0.3 x 0.4 x 0.3 m with water 0.26 m deep (2500 particles, d = 0.021 m).
SceneDesc small_tank(Solver solver) {
  SceneDesc scene = default_scene();
  scene.box_size = {0.3f, 0.4f, 0.3f};
  scene.blocks = {FluidBlock{{-0.15f, -0.2f, -0.15f}, {0.15f, 0.06f, 0.15f}, {0, 0, 0}}};
  scene.params.particle_count = 2500;
  scene.params.solver = double(solver);
  return scene;
}

struct WaterRun {
  Overlaps most;
  int inside = 0;
  bool finite_all = true;
  std::vector<BodyState> end;
};

WaterRun run_in_water(const SceneDesc& scene, double seconds) {
  Simulation sim(scene);
  WaterRun out;
  while (sim.time() < seconds) {
    const StepStats& st = sim.step();
    out.inside += st.body_inside;
    const auto s = sim.bodies();
    for (const BodyState& b : s) out.finite_all = out.finite_all && finite(b);
    if (!out.finite_all) break;
    out.most.add(s, 0.5f * scene.box_size);
    if (verbose() && sim.frame() % 5 == 0)
      std::printf("t %.3f y %.4f %.4f vy %.4f turned %.3f %.3f overlap %.2e substeps %d\n",
                  sim.time(), s.front().position.y(), s.back().position.y(), s.back().velocity.y(),
                  turned(s.front()), turned(s.back()), s.size() > 1 ? overlap(s[0], s[1]) : 0.0,
                  st.substeps);
  }
  for (const auto& v : sim.particles().velocity) out.finite_all = out.finite_all && v.allFinite();
  out.end = sim.bodies();
  if (verbose())
    for (const BodyState& b : out.end)
      std::printf("end: pos %.4f %.4f %.4f q %.4f %.4f %.4f %.4f\n", b.position.x(), b.position.y(),
                  b.position.z(), b.orientation.w(), b.orientation.x(), b.orientation.y(),
                  b.orientation.z());
  return out;
}

// The bound in the water: the rigid runs' (one sub-step's motion) is a sub-step of 1 ms at most
// here too (the solvers' steps are shorter), and the impact is slower (the water brakes it).
TEST_P(BodyContactInWater, HeavyBoxSinksOntoAStaticBox) {
  const Solver solver = GetParam();
  SceneDesc scene = small_tank(solver);
  scene.bodies = {box_body({0, -0.15f, 0}, {0.06f, 0.05f, 0.06f}, BodyKind::fixed),
                  box_body({0.01f, -0.04f, 0}, {0.04f, 0.04f, 0.04f}, BodyKind::dynamic, 2500)};
  const WaterRun r = run_in_water(scene, 0.8);
  ASSERT_TRUE(r.finite_all);
  const BodyState& top = r.end[1];
  std::printf(
      "%s: box onto static box: overlap %.2e m, beyond walls %.2e m, inside %d; rests "
      "at %.5f m (-0.1), speed %.3f m/s, turned %.3f rad\n",
      solver_name(solver), r.most.bodies, r.most.walls, r.inside, lowest(top), top.velocity.norm(),
      turned(top));
  // A particle caught between the two boxes as they close is put out of both at once
  // (Bodies::enforce).
  EXPECT_EQ(r.inside, 0);
  EXPECT_LT(r.most.bodies, kOverlapBound);
  EXPECT_LT(r.most.walls, kOverlapBound);
  EXPECT_NEAR(lowest(top), -0.1, 0.002);
  EXPECT_LT(top.velocity.norm(), 0.05);  // as the heavy box on the floor (bodies_dynamic_test)
  EXPECT_LT(turned(top), 0.05);
}

TEST_P(BodyContactInWater, HeavyBoxSinksOntoADynamicBoxOnTheFloor) {
  const Solver solver = GetParam();
  SceneDesc scene = small_tank(solver);
  scene.bodies = {box_body({0, -0.15f, 0}, {0.06f, 0.05f, 0.06f}, BodyKind::dynamic, 2000),
                  box_body({-0.01f, -0.04f, 0}, {0.04f, 0.04f, 0.04f}, BodyKind::dynamic, 2500)};
  const WaterRun r = run_in_water(scene, 0.8);
  ASSERT_TRUE(r.finite_all);
  std::printf(
      "%s: box onto dynamic box: overlap %.2e m, beyond walls %.2e m, inside %d; bottom "
      "at %.5f (-0.2), top at %.5f m (-0.1), speeds %.3f, %.3f m/s\n",
      solver_name(solver), r.most.bodies, r.most.walls, r.inside, lowest(r.end[0]),
      lowest(r.end[1]), r.end[0].velocity.norm(), r.end[1].velocity.norm());
  EXPECT_EQ(r.inside, 0);
  EXPECT_LT(r.most.bodies, kOverlapBound);
  EXPECT_LT(r.most.walls, kOverlapBound);
  EXPECT_NEAR(lowest(r.end[0]), -0.2, 0.002);
  EXPECT_NEAR(lowest(r.end[1]), -0.1, 0.003);
  for (const BodyState& b : r.end) {
    EXPECT_LT(b.velocity.norm(), 0.05);
    EXPECT_LT(turned(b), 0.05);
  }
}

INSTANTIATE_TEST_SUITE_P(Solvers, BodyContactInWater, body_tests::both_solvers(),
                         body_tests::solver_param_name);

}  // namespace
}  // namespace sph
