// Dynamic bodies (bodies.h: Bodies::advance, contacts; docs/design.md, "Solid bodies"): mass
// properties, floating and sinking with known answers, contact with the floor and other bodies,
// and the momentum of fluid plus bodies in a closed box without gravity.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <numbers>
#include <string>

#include "bodies.h"
#include "body_test_names.h"
#include "measures.h"
#include "sph/mesh_io.h"
#include "sph/simulation.h"

namespace sph {
namespace {

using body_tests::cube_mesh;
using body_tests::solver_name;

using body_tests::verbose;

TEST(BodyMass, VolumesCentresAndInertiaOfTheShapes) {
  BodyDesc box;
  box.shape = BodyShape::box;
  box.half_extents = {0.1f, 0.2f, 0.3f};
  box.scale = 2;
  auto mp = Bodies::mass_properties(box);
  EXPECT_NEAR(mp.volume, 8 * 0.2 * 0.4 * 0.6, 1e-6);
  EXPECT_NEAR(mp.inertia(0, 0), mp.volume / 3 * (0.16 + 0.36), 1e-6);
  EXPECT_NEAR(mp.inertia(2, 2), mp.volume / 3 * (0.04 + 0.16), 1e-6);
  // The same box as a mesh (a unit cube scaled), off its origin: the same volume and inertia
  // about its centre of mass, which is found.
  BodyDesc mesh;
  mesh.shape = BodyShape::mesh;
  mesh.mesh = cube_mesh(0.5f);
  mesh.scale = 0.1f;
  mp = Bodies::mass_properties(mesh);
  EXPECT_NEAR(mp.volume, 0.008, 1e-7);
  EXPECT_NEAR(mp.centre.x(), 0.05, 1e-6);
  EXPECT_NEAR(mp.centre.y(), 0, 1e-6);
  for (int a = 0; a < 3; ++a) EXPECT_NEAR(mp.inertia(a, a), 0.008 / 3 * 0.02, 1e-9);
  EXPECT_NEAR(mp.inertia(0, 1), 0, 1e-9);
  BodyDesc sphere;
  sphere.shape = BodyShape::sphere;
  sphere.radius = 0.1f;
  mp = Bodies::mass_properties(sphere);
  EXPECT_NEAR(mp.volume, 4.18879e-3, 1e-7);
  EXPECT_NEAR(mp.inertia(1, 1), 0.4 * mp.volume * 0.01, 1e-9);
  // A capsule: against a count of lattice points inside it (volume and second moments).
  BodyDesc capsule;
  capsule.shape = BodyShape::capsule;
  capsule.radius = 0.1f;
  capsule.half_length = 0.15f;
  mp = Bodies::mass_properties(capsule);
  const BodyGeometry g(capsule, 0);
  double volume = 0, ixx = 0, iyy = 0;
  const double step = 0.0025, cell = step * step * step;
  for (double x = -0.1 + step / 2; x < 0.1; x += step)
    for (double y = -0.25 + step / 2; y < 0.25; y += step)
      for (double z = -0.1 + step / 2; z < 0.1; z += step)
        if (g.distance(Eigen::Vector3f(float(x), float(y), float(z))) < 0) {
          volume += cell;
          ixx += cell * (y * y + z * z);
          iyy += cell * (x * x + z * z);
        }
  EXPECT_NEAR(mp.volume / volume, 1, 0.005);
  EXPECT_NEAR(mp.inertia(0, 0) / ixx, 1, 0.01);
  EXPECT_NEAR(mp.inertia(1, 1) / iyy, 1, 0.01);
}

// A tank 0.4 x 0.5 x 0.4 m with water to y = top, d = 0.02 m at 5000 particles.
SceneDesc tank(int particles, Solver solver, float top = 0.0f) {
  SceneDesc scene = default_scene();
  scene.box_size = {0.4f, 0.5f, 0.4f};
  scene.blocks = {FluidBlock{{-0.2f, -0.25f, -0.2f}, {0.2f, top, 0.2f}, {0, 0, 0}}};
  scene.params.particle_count = particles;
  scene.params.solver = double(solver);
  return scene;
}

struct FloatResult {
  double draft_ratio = 0;  // mean draft over the expected one, last third of the run
  double lowest = 1e9;     // the body's lowest point over the run, m
  // The body's mean speed over the last 0.15 s (its displacement over the time): its velocity at
  // one instant is the jostle of the water and the floor's contact, which swung between 0.01 and
  // 0.2 m/s over the last 0.15 s of the heavy box's run, so one sample read 0.02 or 0.08 m/s
  // after changes that only moved the rounding (docs/design.md, "Moving bodies").
  double final_speed = 0;
  double final_lowest = 0;  // the body's lowest point at the end, m
  int inside = 0;           // fluid particles inside the body, summed over the steps
};

// A body of the given density released into the tank with its bottom at the expected draft
// plus `lift`: its draft (the free surface far from it less its lowest point) over the expected
// one, averaged over the last third of the run.
FloatResult float_body(Solver solver, const BodyDesc& body, double expected_draft, double seconds,
                       int particles = 5000) {
  // The body's volume under a plane h above its lowest point (upright box, or sphere).
  const auto submerged = [&](double h) {
    if (body.shape == BodyShape::sphere) {
      const double r = body.radius;
      h = std::min(h, 2 * r);
      return 3.14159265 * h * h * (3 * r - h) / 3;
    }
    return 4.0 * body.half_extents.x() * body.half_extents.z() *
           std::min(h, 2.0 * body.half_extents.y());
  };
  SceneDesc scene = tank(particles, solver);
  scene.bodies = {body};
  Simulation sim(scene);
  FloatResult out;
  double sum = 0;
  int samples = 0;
  const auto lowest_point = [&] {
    const BodyState s = sim.bodies()[0];
    BodyDesc at = s.desc;
    at.position = s.position;
    at.orientation = s.orientation;
    double low = 1e9;
    for (const auto& p : body_extreme_points(at)) low = std::min(low, double(p.y()));
    return low;
  };
  bool late = false;
  double late_time = 0;
  Eigen::Vector3f late_position{0, 0, 0};
  while (sim.time() < seconds) {
    const StepStats& st = sim.step();
    out.inside += st.body_inside;
    const double low = lowest_point();
    out.lowest = std::min(out.lowest, low);
    const double draft =
        report::mass_level(double(sim.particle_mass()) * double(sim.particles().size()),
                           sim.parameters().rest_density, sim.scene().box_size, low, submerged) -
        low;
    if (verbose() && sim.frame() % 10 == 0)
      std::printf(
          "t %.2f draft %.4f (%.3f; top particles' level %.4f) y %.4f vy %.4f substeps %d\n",
          sim.time(), draft, draft / expected_draft,
          report::surface_level(sim.particles().position, sim.scene().box_size, sim.spacing(),
                                0.12f) -
              low,
          sim.bodies()[0].position.y(), sim.bodies()[0].velocity.y(), st.substeps);
    if (!late && sim.time() > seconds - 0.15) {
      late = true;
      late_time = sim.time();
      late_position = sim.bodies()[0].position;
    }
    if (sim.time() > seconds * 2 / 3) {
      sum += draft;
      ++samples;
    }
  }
  out.draft_ratio = sum / samples / expected_draft;
  out.final_speed = (sim.bodies()[0].position - late_position).norm() / (sim.time() - late_time);
  out.final_lowest = lowest_point();
  return out;
}

BodyDesc floating_box(float density, float bottom) {
  BodyDesc b;
  b.shape = BodyShape::box;
  b.kind = BodyKind::dynamic;
  b.density = density;
  b.half_extents = {0.06f, 0.06f, 0.06f};
  b.position = {0, bottom + 0.06f, 0};
  return b;
}

class Floating : public ::testing::TestWithParam<Solver> {};

// A box of width b, height h and density s rho0 floating upright: its draft T = s h, and it is
// stable upright when its metacentre lies above its centre of mass, GM = T / 2 + b^2 / (12 T) -
// h / 2 > 0 (the buoyancy's centre, T / 2 over the bottom, moves with a small tilt by b^2 / (12 T)
// times the angle). At s = 0.5 a cube has GM = -h / 12 and tips, a box twice as wide as high
// GM = 5 h / 12 and stays upright.
double metacentric_height(double b, double h, double s) {
  const double T = s * h;
  return T / 2 + b * b / (12 * T) - h / 2;
}

// The box of sph-report's floating_box: 0.2 m wide, 0.1 m high (stable upright at 500 kg/m^3).
BodyDesc flat_box(float density, float bottom) {
  BodyDesc b = floating_box(density, bottom);
  b.half_extents = {0.1f, 0.05f, 0.1f};
  b.position = {0, bottom + 0.05f, 0};
  return b;
}

// Released with its bottom 0.035 m under the surface (the answer is 0.05 m, 2.5 d), the flat box
// of 500 kg/m^3 settles with its draft at half its height, the level taken from the water's mass
// over rho0 (report::mass_level): the box on its own lattice (bodies.h: Bodies::sample) displaces
// its true volume wherever the fluid's lattice falls. This test used to float a cube, which at half
// the water's density is not stable upright (metacentric_height < 0; Metacentre below): it tipped
// within a few seconds, faster or slower by the rounding of its start, and its draft from its
// lowest corner read 0.98-1.21 (Müller) and 0.99-1.14 (DFSPH) at 5000-40,000 particles over 2 s.
// Measured here: DFSPH 0.981, Müller's solver 0.970 (0.988 and 0.921 before the bodies took the
// walls' slip, here free: Bodies::friction_velocities), held to the 5% and to 10%
// (docs/design.md, "Solid bodies").
TEST_P(Floating, BoxOfHalfTheWatersDensityFloatsAtHalfItsHeight) {
  const Solver solver = GetParam();
  const double expected = 0.5 * 0.1;
  ASSERT_GT(metacentric_height(0.2, 0.1, 0.5), 0);
  const FloatResult r = float_body(solver, flat_box(500, -0.035f), expected, 1.2);
  std::printf("%s: box 500 kg/m^3: draft / expected %.4f, final speed %.4f m/s\n",
              solver_name(solver), r.draft_ratio, r.final_speed);
  EXPECT_EQ(r.inside, 0);
  EXPECT_NEAR(r.draft_ratio, 1, solver == Solver::dfsph ? 0.05 : 0.10);
  EXPECT_LT(r.final_speed, 0.05);
}

// Metacentric stability: started 10 degrees off upright in still water, a cube of 500 kg/m^3
// (GM = -0.01 m) tips over towards its stable pose, an edge down at 45 degrees, while the flat
// box of the same density (GM = +0.042 m) rights itself. Measured after 2 s (5000 particles, 1
// and 2 threads): the cube at 44.4 degrees under DFSPH and 39.4 / 39.2 under Müller's solver
// (40.9 after 4 s), the flat box at 1.1 / 1.0 and 0.6 / 1.3 degrees. From 3 degrees DFSPH tips the
// cube as far (43.1 degrees), but Müller's start-up (its column compacting by g depth / k) first
// rights it (0.0 degrees at 0.25 s, 4.4 at 2 s).
class Metacentre : public ::testing::TestWithParam<Solver> {};

TEST_P(Metacentre, ACubeOfHalfTheWatersDensityTipsAndAFlatBoxRightsItself) {
  const Solver solver = GetParam();
  ASSERT_LT(metacentric_height(0.12, 0.12, 0.5), 0);
  ASSERT_GT(metacentric_height(0.2, 0.1, 0.5), 0);
  const auto tilt_after = [&](BodyDesc body, double seconds) {
    SceneDesc scene = tank(5000, solver);
    body.orientation = Eigen::Quaternionf(
        Eigen::AngleAxisf(10.0f * float(std::numbers::pi) / 180, Eigen::Vector3f::UnitZ()));
    scene.bodies = {body};
    Simulation sim(scene);
    while (sim.time() < seconds) EXPECT_EQ(sim.step().body_inside, 0);
    const Eigen::Vector3f up = sim.bodies()[0].orientation * Eigen::Vector3f::UnitY();
    return std::acos(std::min(1.0f, std::abs(up.y()))) * 180 / std::numbers::pi;
  };
  const double cube = tilt_after(floating_box(500, -0.05f), 2.0);
  const double flat = tilt_after(flat_box(500, -0.05f), 2.0);
  std::printf("%s: tilt after 2 s from 10 degrees: cube %.1f degrees, flat box %.1f degrees\n",
              solver_name(solver), cube, flat);
  EXPECT_GT(cube, 30);
  EXPECT_LT(cube, 50);
  EXPECT_LT(flat, 3);
}

INSTANTIATE_TEST_SUITE_P(Solvers, Metacentre, body_tests::both_solvers(),
                         body_tests::solver_param_name);

// A box of 2000 kg/m^3 sinks and rests on the floor, never through it.
TEST_P(Floating, HeavyBoxSinksAndRestsOnTheFloor) {
  const Solver solver = GetParam();
  const FloatResult r = float_body(solver, floating_box(2000, -0.04f), 0.12, 0.9);
  std::printf("%s: box 2000 kg/m^3: lowest point %.5f m (floor -0.25), final speed %.4f m/s\n",
              solver_name(solver), r.lowest, r.final_speed);
  EXPECT_EQ(r.inside, 0);
  EXPECT_GE(r.lowest, -0.25 - 1e-4);
  EXPECT_LT(r.final_lowest, -0.25 + 0.01);  // on the floor: within half a spacing
  EXPECT_LT(r.final_speed, 0.05);
}

// A cube of 2500 kg/m^3 released at rest under the surface (its top 0.06 m under it, its bottom
// 0.12 m over the floor): denser than water, it accelerates downwards from the start, at
// g (rho_b - rho0) / (rho_b + C rho0) with C the added-mass coefficient (about 0.7 for a cube),
// and never rises. The fluid's own start carries it a little under DFSPH: the water falls freely
// until its compression reaches the solver's tolerance and the floor then stops it, the cube
// with it (measured: a rise of 0.016 d). Held to a twentieth of the spacing over the first 0.05 s
// at a step of 0.25 ms. In this tank the fluid lattice's first layer beside the face x = 0.03 m
// lies 2.1 mm (0.1 d) off it: a projection margin wider than that moves those particles at the
// first sub-step (Bodies::enforce).
TEST_P(Floating, HeavyBoxReleasedAtRestNeverRises) {
  const Solver solver = GetParam();
  SceneDesc scene = default_scene();
  scene.box_size = {0.3f, 0.4f, 0.3f};
  scene.blocks = {FluidBlock{{-0.15f, -0.2f, -0.15f}, {0.15f, 0.06f, 0.15f}, {0, 0, 0}}};
  scene.params.particle_count = 2500;
  scene.params.solver = double(solver);
  scene.params.time_step = 0.00025;
  BodyDesc box = floating_box(2500, 0);
  box.half_extents = {0.04f, 0.04f, 0.04f};
  box.position = {-0.01f, -0.04f, 0};
  scene.bodies = {box};
  Simulation sim(scene);
  const double d = sim.spacing();
  const double y0 = sim.bodies()[0].position.y();
  double rise = 0, upward = 0;
  int inside = 0;
  while (sim.time() < 0.05) {
    inside += sim.step().body_inside;
    const BodyState s = sim.bodies()[0];
    rise = std::max(rise, double(s.position.y()) - y0);
    upward = std::max(upward, double(s.velocity.y()));
    if (verbose())
      std::printf("t %.5f rise %+.3e m vy %+.4f m/s\n", sim.time(), s.position.y() - y0,
                  s.velocity.y());
  }
  std::printf(
      "%s: cube of 2500 kg/m^3 released at rest: largest rise %.2e m (%.3f d), largest "
      "upward speed %.4f m/s, at 0.05 s %.4f m/s\n",
      solver_name(solver), rise, rise / d, upward, sim.bodies()[0].velocity.y());
  EXPECT_EQ(inside, 0);
  EXPECT_LT(rise, 0.05 * d);
  EXPECT_LT(sim.bodies()[0].velocity.y(), 0);  // sinking by then
}

// The volume of a sphere of radius r below the plane at height h above its lowest point.
double cap_fraction(double h, double r) {
  h = std::clamp(h, 0.0, 2 * r);
  return h * h * (3 * r - h) / (4 * r * r * r);
}

// A sphere of 900 kg/m^3 floats with 0.9 of its volume under the surface, the level from the
// water's mass as above, averaged over 1.67-2.5 s. Its layers follow its surface (bodies.h:
// Bodies::sample_layers). Measured with the free-slip body of the parameter's default: 0.891
// under DFSPH and 0.935 under Müller's solver (0.932 and 0.936 at 10k and 20k); with no slip
// 0.871 and 0.879; with the body's own velocity in the viscosity (half slip) 0.874 (0.877 at 10k
// and 20k; 0.888 after 10 s, still sinking slowly) and 0.896. Held to 5%. On the fluid's lattice
// the sphere read 0.948 (DFSPH, 5000, 4 s), 0.882 and 0.894 (10k, 20k).
TEST_P(Floating, SphereFloatsWithTheRightSubmergedVolume) {
  const Solver solver = GetParam();
  BodyDesc sphere;
  sphere.shape = BodyShape::sphere;
  sphere.kind = BodyKind::dynamic;
  sphere.density = 900;
  sphere.radius = 0.07f;
  sphere.position = {0, 0.0f, 0};
  const double r = sphere.radius;
  const FloatResult res = float_body(solver, sphere, 1.0, 2.5);
  const double fraction = cap_fraction(res.draft_ratio, r);
  std::printf(
      "%s: sphere 900 kg/m^3: draft %.4f m, submerged fraction %.4f (0.9), final speed "
      "%.4f m/s\n",
      solver_name(solver), res.draft_ratio, fraction, res.final_speed);
  EXPECT_EQ(res.inside, 0);
  EXPECT_NEAR(fraction, 0.9, 0.045);
  EXPECT_LT(res.final_speed, 0.05);
}

INSTANTIATE_TEST_SUITE_P(Solvers, Floating, body_tests::both_solvers(),
                         body_tests::solver_param_name);

// Without gravity, a fluid ball in the middle of the box and a dynamic sphere shot into it: the
// fluid's and the body's momentum together stay what the sphere started with (the walls, the
// only outside force, are never reached: checked), while the fluid takes a good part of it.
class Momentum : public ::testing::TestWithParam<Solver> {};

TEST_P(Momentum, FluidPlusBodyKeepTheirMomentumWithoutGravity) {
  const Solver solver = GetParam();
  SceneDesc scene = default_scene();
  scene.box_size = {0.5f, 0.5f, 0.5f};
  scene.blocks.clear();
  scene.spheres = {FluidSphere{{0.02f, 0, 0}, 0.11f, {0, 0, 0}}};
  scene.params.gravity = 0;
  scene.params.particle_count = 3000;
  scene.params.solver = double(solver);
  BodyDesc ball;
  ball.shape = BodyShape::sphere;
  ball.kind = BodyKind::dynamic;
  ball.density = 1000;
  ball.radius = 0.04f;
  ball.position = {-0.16f, 0.01f, 0};
  ball.velocity = {1.0f, 0, 0};
  scene.bodies = {ball};
  Simulation sim(scene);
  const double m = sim.particle_mass();
  const double mass = 1000 * 4.18879 * 0.04 * 0.04 * 0.04;
  const auto momentum = [&] {
    Eigen::Vector3d p = mass * sim.bodies()[0].velocity.cast<double>();
    for (const auto& v : sim.particles().velocity) p += m * v.cast<double>();
    return p;
  };
  const Eigen::Vector3d start = momentum();
  const float h = sim.support_radius();
  double drift = 0;
  while (sim.time() < 0.15) {
    const StepStats& s = sim.step();
    ASSERT_EQ(s.body_inside, 0);
    for (const auto& x : sim.particles().position)
      ASSERT_LT(x.cwiseAbs().maxCoeff(), 0.25f - h) << "the fluid reached a wall";
    drift = std::max(drift, (momentum() - start).norm());
  }
  double fluid = 0;
  for (const auto& v : sim.particles().velocity) fluid += m * v.x();
  std::printf(
      "%s: momentum %.5f kg m/s at the start; the fluid took %.3f of it; largest drift "
      "%.2e kg m/s (%.2e of it); the body at %.3f m/s\n",
      solver_name(solver), start.x(), fluid / start.x(), drift, drift / start.norm(),
      sim.bodies()[0].velocity.x());
  EXPECT_GT(fluid, 0.2 * start.x());  // the body did push the fluid
  // Float sums of 3000 particles: measured 6.6e-7 (Müller), 8.6e-8 (DFSPH) of the momentum.
  EXPECT_LT(drift, 1e-5 * start.norm());
}

INSTANTIATE_TEST_SUITE_P(Solvers, Momentum, body_tests::both_solvers(),
                         body_tests::solver_param_name);

}  // namespace
}  // namespace sph
