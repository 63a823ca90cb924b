// Solid bodies in the flow (bodies.h), for both solvers: no fluid particle ever ends inside a
// body in a dam break onto it or dragged and turned fast through a pool, a submerged fixed box
// feels Archimedes' force and the hydrostatic pressure on its bottom, and a sphere and a capsule
// Archimedes' force (docs/design.md, "Solid bodies", for the figures).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <set>
#include <string>
#include <vector>

#include "body_test_names.h"
#include "sph/mesh_io.h"
#include "sph/simulation.h"

namespace sph {
namespace {

using body_tests::solver_name;

// An octahedron of "radius" 1 (its vertices on the axes), outward wound: the mesh shape.
std::shared_ptr<const TriangleMesh> octahedron() {
  auto mesh = std::make_shared<TriangleMesh>();
  mesh->vertices = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};
  mesh->triangles = {{0, 2, 4}, {2, 1, 4}, {1, 3, 4}, {3, 0, 4},
                     {2, 0, 5}, {1, 2, 5}, {3, 1, 5}, {0, 3, 5}};
  check_closed(*mesh, "octahedron");
  return mesh;
}

BodyDesc body_of(BodyShape shape) {
  BodyDesc b;
  b.shape = shape;
  b.position = {0.05f, -0.14f, 0};  // the box and the capsule's lowest point on the floor
  switch (shape) {
    case BodyShape::box:
      b.half_extents = {0.05f, 0.06f, 0.08f};
      break;
    case BodyShape::sphere:
      b.radius = 0.07f;
      b.position.y() = -0.13f;
      break;
    case BodyShape::capsule:  // lying across the flow, turned 90 degrees about x
      b.radius = 0.05f;
      b.half_length = 0.06f;
      b.orientation = Eigen::Quaternionf(Eigen::AngleAxisf(1.5707963f, Eigen::Vector3f::UnitX()));
      break;
    case BodyShape::mesh:
      b.mesh = octahedron();
      b.mesh_path = "octahedron";
      b.scale = 0.08f;
      b.position.y() = -0.12f;
      b.orientation =
          Eigen::Quaternionf(Eigen::AngleAxisf(0.4f, Eigen::Vector3f(1, 1, 0).normalized()));
      break;
  }
  return b;
}

struct Case {
  BodyShape shape;
  Solver solver;
};

// The parameterised tests' cases: every shape under both solvers, named shape_solver.
auto every_shape_and_solver() {
  return ::testing::Values(
      Case{BodyShape::box, Solver::mueller2003}, Case{BodyShape::box, Solver::dfsph},
      Case{BodyShape::sphere, Solver::mueller2003}, Case{BodyShape::sphere, Solver::dfsph},
      Case{BodyShape::capsule, Solver::mueller2003}, Case{BodyShape::capsule, Solver::dfsph},
      Case{BodyShape::mesh, Solver::mueller2003}, Case{BodyShape::mesh, Solver::dfsph});
}
std::string case_name(const ::testing::TestParamInfo<Case>& info) {
  return std::string(to_string(info.param.shape)) + "_" + solver_name(info.param.solver);
}

class DamBreakOntoBody : public ::testing::TestWithParam<Case> {};

// A column released onto a body on the floor: every step, no particle inside it (count_inside),
// and the projection (the safety net) rarely needed, never deeper than a fraction of the spacing:
// the boundary particles' pressure holds the fluid off.
TEST_P(DamBreakOntoBody, NoFluidEverInsideTheBody) {
  const Case c = GetParam();
  SceneDesc scene = default_scene();
  scene.box_size = {0.5f, 0.4f, 0.24f};
  scene.blocks = {FluidBlock{{-0.25f, -0.2f, -0.12f}, {-0.1f, 0.1f, 0.12f}, {0, 0, 0}}};
  scene.bodies = {body_of(c.shape)};
  scene.params.particle_count = 2500;
  scene.params.solver = double(c.solver);
  Simulation sim(scene);
  const float d = sim.spacing();
  ASSERT_GT(sim.body_boundary_particles(0).size(), 20u);
  int corrections = 0;
  double deepest = 0;
  while (sim.time() < 0.7) {
    const StepStats& s = sim.step();
    ASSERT_EQ(s.body_inside, 0) << "at t = " << sim.time();
    EXPECT_EQ(s.particles_outside, 0);
    corrections += s.body_corrections;
    if (std::getenv("VERBOSE") && s.body_corrections)
      std::printf("t %.3f corr %d deep %.3f d\n", sim.time(), s.body_corrections,
                  s.body_penetration_max / d);
    deepest = std::max(deepest, s.body_penetration_max);
  }
  // The front reached the body: particles on the far side of its centre line.
  int past = 0;
  for (const auto& x : sim.particles().position) past += x.x() > 0.05f + 0.09f ? 1 : 0;
  EXPECT_GT(past, 50);
  std::printf("%s %s: %zu particles, %zu boundary particles, %d projections, deepest %.3f d\n",
              std::string(to_string(c.shape)).c_str(), solver_name(c.solver),
              sim.particles().size(), sim.body_boundary_particles(0).size(), corrections,
              deepest / d);
  EXPECT_LT(deepest, 0.5 * d);
}

INSTANTIATE_TEST_SUITE_P(Shapes, DamBreakOntoBody, every_shape_and_solver(), case_name);

// Each shape made kinematic and dragged at 1.5 m/s through the middle of a pool 0.2 m deep while
// it turns at 8 rad/s (a rotated mesh and capsule as in the dam break above): after every step no
// fluid particle is inside it, none left the box, and the fluid took momentum along the drag.
class DraggedBody : public ::testing::TestWithParam<Case> {};

TEST_P(DraggedBody, NoFluidEverInsideAShapeDraggedAndTurnedFast) {
  const Case c = GetParam();
  SceneDesc scene = default_scene();
  scene.box_size = {0.5f, 0.4f, 0.24f};
  scene.blocks = {FluidBlock{{-0.25f, -0.2f, -0.12f}, {0.25f, 0.0f, 0.12f}, {0, 0, 0}}};
  BodyDesc body = body_of(c.shape);
  body.kind = BodyKind::kinematic;
  body.position = {-0.13f, -0.09f, 0};
  body.velocity = {1.5f, 0, 0};
  body.angular_velocity = {0, 0, 8};
  scene.bodies = {body};
  scene.params.particle_count = 2500;
  scene.params.solver = double(c.solver);
  Simulation sim(scene);
  int steps = 0, corrections = 0;
  while (sim.time() < 0.15) {
    const StepStats& s = sim.step();
    ASSERT_EQ(s.body_inside, 0) << "at t = " << sim.time();
    ASSERT_EQ(s.particles_outside, 0) << "at t = " << sim.time();
    corrections += s.body_corrections;
    ++steps;
  }
  // The fluid just ahead: the five particles nearest in front of the body's centre, within
  // 0.03 m of its line of motion.
  const BodyState b = sim.bodies()[0];
  const Particles& ps = sim.particles();
  std::vector<std::pair<float, float>> ahead;  // (distance ahead, speed along the drag)
  for (std::size_t i = 0; i < ps.size(); ++i) {
    const Eigen::Vector3f rel = ps.position[i] - b.position;
    if (rel.x() > 0 && std::abs(rel.y()) < 0.03f && std::abs(rel.z()) < 0.03f)
      ahead.emplace_back(rel.x(), ps.velocity[i].x());
  }
  ASSERT_GE(ahead.size(), 5u);
  std::partial_sort(ahead.begin(), ahead.begin() + 5, ahead.end());
  double ahead_speed = 0;
  for (int i = 0; i < 5; ++i) ahead_speed += ahead[std::size_t(i)].second / 5;
  const float turned =
      2 * std::acos(std::min(1.0f, std::abs((b.orientation * body.orientation.inverse()).w())));
  std::printf(
      "%s %s: %d steps, %d projections, at x = %.3f m, turned %.2f rad, the fluid just "
      "ahead at %.2f m/s\n",
      std::string(to_string(c.shape)).c_str(), solver_name(c.solver), steps, corrections,
      b.position.x(), turned, ahead_speed);
  EXPECT_NEAR(b.position.x(), -0.13f + 1.5f * float(sim.time()), 1e-3f);  // through the pool
  EXPECT_NEAR(turned, 8 * sim.time(), 0.01);
  EXPECT_GT(ahead_speed, 0.3 * 1.5);  // pushed along
}

INSTANTIATE_TEST_SUITE_P(Shapes, DraggedBody, every_shape_and_solver(), case_name);

// Where still water settles beside a fixed box whose faces fall between the fluid's lattice
// points (half edge 3.14 d, its bottom 2.5 d under the surface): the first layer of fluid
// under its bottom and beside its sides lies d/2 from the face, as beside a wall, on average
// over the last 0.4 s of 0.8 s: the boundary's effective face is the true one. Measured
// (d = 0.0203 m) under the bottom 0.46 d (Müller's solver) and 0.61 d (DFSPH), beside the sides
// 0.45 d (DFSPH; Müller's solver leaves the fill's gap there, below); the box sampled on the
// fluid's lattice read 0.25 d under it and 0.92 d (or more than d) beside it, and DFSPH's
// boundary without its hydrostatic term (bodies.h) 0.66 d and 0.65 d.
class EffectiveFace : public ::testing::TestWithParam<Solver> {};

TEST_P(EffectiveFace, StillWaterRestsHalfASpacingFromEveryFaceOfAnOffLatticeBox) {
  const Solver solver = GetParam();
  SceneDesc scene = default_scene();
  scene.box_size = {0.4f, 0.5f, 0.4f};
  scene.blocks = {FluidBlock{{-0.2f, -0.25f, -0.2f}, {0.2f, 0.0f, 0.2f}, {0, 0, 0}}};
  scene.params.particle_count = 5000;
  scene.params.solver = double(solver);
  BodyDesc box;
  box.shape = BodyShape::box;
  const float half = 0.0637f;
  box.half_extents = {half, half, half};
  box.position = {0, 0.013f, 0};
  scene.bodies = {box};
  Simulation sim(scene);
  const float d = sim.spacing();
  const float bottom = box.position.y() - half;
  double under = 0, beside = 0;
  int n_under = 0, n_beside = 0;
  while (sim.time() < 0.8) {
    ASSERT_EQ(sim.step().body_inside, 0);
    if (sim.time() < 0.4) continue;
    for (const auto& x : sim.particles().position) {
      if (std::abs(x.x()) < 0.03f && std::abs(x.z()) < 0.03f && x.y() < bottom &&
          x.y() > bottom - d) {
        under += bottom - x.y();
        ++n_under;
      }
      if (std::abs(x.z()) < 0.03f && x.y() > bottom + 0.02f && x.y() < -0.02f &&
          std::abs(x.x()) > half && std::abs(x.x()) < half + d) {
        beside += std::abs(x.x()) - half;
        ++n_beside;
      }
    }
  }
  ASSERT_GT(n_under, 100);
  under /= n_under * d;
  beside = n_beside > 0 ? beside / (n_beside * d) : 0;
  std::printf("%s: the first layer %.3f d under the bottom, %.3f d beside the sides (%d samples)\n",
              solver_name(solver), under, beside, n_beside);
  EXPECT_NEAR(under, 0.5, 0.15);
  // Beside the sides, at most 2.5 d under the surface, the fill's first column is 1.1 d off the
  // face once the points nearer than 0.35 d are taken out (Bodies::remove_fluid_inside): DFSPH
  // closes that gap, Müller's solver does not within 0.8 s (no sample within d of the face).
  if (solver == Solver::dfsph) {
    ASSERT_GT(n_beside, 100);
    EXPECT_NEAR(beside, 0.5, 0.15);
  }
}

INSTANTIATE_TEST_SUITE_P(Solvers, EffectiveFace, body_tests::both_solvers(),
                         body_tests::solver_param_name);

// The fluid beside a face of a body whose own lattice has another spacing than the fluid's sums
// the rest density, under both solvers: a fixed box 0.07 m high in a tank full of fluid at rest
// without gravity (d = 0.02 m), its top face on a cell face of the fluid, is sampled in 4 layers
// of 0.0175 m (bodies.h: Bodies::sample), each boundary particle 0.875 of the fluid's mass. The
// layer of fluid on that face then sums about the interior's density: measured 1.0075 rho0
// (Müller's solver) and 1.0114 rho0 (DFSPH), the rest the quadrature of a lattice of another
// spacing; with the fluid's mass for the boundary particles 1.040 and 1.034.
class BoundaryMass : public ::testing::TestWithParam<Solver> {};

TEST_P(BoundaryMass, FluidOnAFaceOfAnotherSpacingHasTheRestDensity) {
  const Solver solver = GetParam();
  SceneDesc scene = default_scene();
  scene.box_size = {0.4f, 0.4f, 0.4f};
  scene.blocks = {FluidBlock{{-0.2f, -0.2f, -0.2f}, {0.2f, 0.2f, 0.2f}, {0, 0, 0}}};
  scene.params.particle_count = 8000;  // d = 0.02 m
  scene.params.gravity = 0;
  scene.params.time_step = 1e-5;  // one short step: the sums at the lattice's positions
  scene.params.solver = double(solver);
  BodyDesc box;
  box.shape = BodyShape::box;
  box.half_extents = {0.06f, 0.035f, 0.06f};
  box.position = {0, -0.035f, 0};  // the top face at y = 0, a cell face of the fluid
  scene.bodies = {box};
  Simulation sim(scene);
  ASSERT_NEAR(sim.spacing(), 0.02f, 1e-5f);
  sim.step();
  const double rho0 = scene.params.rest_density;
  double on_face = 0, interior = 0;
  int n_face = 0, n_interior = 0;
  const Particles& ps = sim.particles();
  for (std::size_t i = 0; i < ps.size(); ++i) {
    const Eigen::Vector3f& x = ps.position[i];
    if (std::abs(x.x()) < 0.035f && std::abs(x.z()) < 0.035f && x.y() > 0 && x.y() < 0.02f) {
      on_face += ps.density[i];
      ++n_face;
    }
    if (std::abs(x.x()) < 0.035f && std::abs(x.z()) < 0.035f && x.y() > 0.08f && x.y() < 0.1f) {
      interior += ps.density[i];
      ++n_interior;
    }
  }
  ASSERT_EQ(n_face, 16);
  ASSERT_EQ(n_interior, 16);
  on_face /= n_face * rho0;
  interior /= n_interior * rho0;
  std::printf("%s: density on the face %.4f rho0, in the interior %.4f rho0\n", solver_name(solver),
              on_face, interior);
  EXPECT_NEAR(interior, 1, 0.002);
  EXPECT_NEAR(on_face, 1, 0.02);
}

INSTANTIATE_TEST_SUITE_P(Solvers, BoundaryMass, body_tests::both_solvers(),
                         body_tests::solver_param_name);

// A fixed box of 0.12 m submerged in still water, on the fluid's lattice (d = 0.02 m): the net
// force of the fluid on it is the weight of the water it displaces (Archimedes), and the pressure
// on its bottom face, the fluid's load on the face per area, is rho0 g depth.
class SubmergedBox : public ::testing::TestWithParam<Solver> {};

// The fluid's vertical load per area on the boundary particles of the box's lower (upper) half
// whose columns lie within |x|, |z| < inner of its axis: those columns' footprint is the area.
struct FaceLoads {
  double bottom = 0, top = 0;  // Pa, both positive when the fluid pushes on the face
};
FaceLoads face_loads(const std::vector<SurfaceLoad>& loads, float inner) {
  std::set<float> xs, zs;
  double up = 0, down = 0;
  for (const SurfaceLoad& l : loads) {
    if (std::abs(l.position.x()) >= inner || std::abs(l.position.z()) >= inner) continue;
    xs.insert(l.position.x());
    zs.insert(l.position.z());
    (l.position.y() < 0 ? up : down) += l.force.y();
  }
  // The columns' footprint: their count times the lattice's cell along each axis.
  const auto cell = [](const std::set<float>& v) {
    return v.size() < 2 ? 0.0 : double(*v.rbegin() - *v.begin()) / double(v.size() - 1);
  };
  const double area = double(xs.size()) * cell(xs) * double(zs.size()) * cell(zs);
  return area > 0 ? FaceLoads{up / area, -down / area} : FaceLoads{};
}

TEST_P(SubmergedBox, ArchimedesAndBottomPressure) {
  const Solver solver = GetParam();
  SceneDesc scene = default_scene();
  scene.box_size = {0.4f, 0.6f, 0.4f};
  scene.blocks = {FluidBlock{{-0.2f, -0.3f, -0.2f}, {0.2f, 0.1f, 0.2f}, {0, 0, 0}}};
  BodyDesc box;
  box.shape = BodyShape::box;
  box.half_extents = {0.06f, 0.06f, 0.06f};
  box.position = {0, -0.1f, 0};
  scene.bodies = {box};
  scene.params.particle_count = 8000;  // d = 0.02 m
  scene.params.solver = double(solver);
  Simulation sim(scene);
  const float d = sim.spacing();
  ASSERT_NEAR(d, 0.02f, 1e-5f);
  const double rho0 = scene.params.rest_density, g = scene.params.gravity;
  const double volume = 0.12 * 0.12 * 0.12;
  const double bottom = -0.16, top_face = -0.04;
  double force_sum = 0, face_sum = 0, expected_face_sum = 0, top_sum = 0, expected_top_sum = 0;
  double layer_sum = 0, expected_layer_sum = 0;
  int samples = 0;
  while (sim.time() < 1.2) {
    const StepStats& s = sim.step();
    ASSERT_EQ(s.body_inside, 0);
    if (sim.time() < 0.4) continue;
    const Particles& ps = sim.particles();
    double top = -1, p = 0, expected = 0;
    int n = 0;
    for (const auto& x : ps.position) top = std::max(top, double(x.y()));
    top += 0.5 * d;
    // The layer of fluid under the bottom face, away from its edges.
    for (std::size_t i = 0; i < ps.size(); ++i) {
      const Eigen::Vector3f& x = ps.position[i];
      if (std::abs(x.x()) < 0.04f && std::abs(x.z()) < 0.04f &&
          std::abs(x.y() - (bottom - 0.5 * d)) < 0.5 * d) {
        p += ps.pressure[i];
        expected += rho0 * g * (top - x.y());
        ++n;
      }
    }
    ASSERT_GT(n, 0);
    layer_sum += p / n;
    expected_layer_sum += expected / n;
    const FaceLoads faces = face_loads(sim.body_surface_loads(0), 0.04f);
    face_sum += faces.bottom;
    expected_face_sum += rho0 * g * (top - bottom);
    top_sum += faces.top;
    expected_top_sum += rho0 * g * (top - top_face);
    force_sum += sim.body_forces()[0].force.y();
    ++samples;
  }
  ASSERT_GT(samples, 10);
  const double force_ratio = force_sum / samples / (rho0 * g * volume);
  const double face_ratio = face_sum / expected_face_sum;
  std::printf(
      "%s: Archimedes force / (rho0 g V) = %.3f, bottom face's load per area / (rho0 g depth) = "
      "%.3f (top face %.3f), the fluid layer under it %.3f\n",
      solver_name(solver), force_ratio, face_ratio, top_sum / expected_top_sum,
      layer_sum / expected_layer_sum);
  // Averaged from 0.4 to 1.2 s, after the start's sloshing (docs/design.md, "Solid bodies", for
  // the figures): both within the 5% under both solvers. The pressure of the fluid layer
  // under the face is printed beside them: under Müller's solver it falls short of the face's load
  // (the layers beside a boundary alternate above and below the hydrostatic pressure), so the face
  // is measured by what the fluid does to it.
  EXPECT_NEAR(force_ratio, 1.0, 0.05);
  EXPECT_NEAR(face_ratio, 1.0, 0.05);
}

INSTANTIATE_TEST_SUITE_P(Solvers, SubmergedBox, body_tests::both_solvers(),
                         body_tests::solver_param_name);

// Archimedes for the other shapes: a fixed sphere (r = 0.07 m), capsule (r = 0.05 m, its segment
// 0.12 m) and a cube mesh (0.12 m, turned 29 degrees off every axis) fully under water in the
// tests' tank at 5000 particles (d = 0.022 m, the sphere's radius 3.2 d), the fluid's force
// averaged over 0.8-1.6 s against rho0 g V. The sphere's and capsule's layers follow their
// surface (bodies.h: Bodies::sample_layers) and the mesh keeps the part of each cell its surface
// cuts (Bodies::sample), so the displaced volume is the shape's at any offset of the fluid's
// lattice. On the fluid's lattice, by whole cells, the sphere read 1.087 and the capsule 1.074
// here under DFSPH (0.985 / 0.971 at 20k / 10k), the turned cube mesh 1.332 (Müller 1.316; 0.773
// and 0.731 at 10k). Measured with the parameter's free slip: DFSPH 1.025 (sphere), 1.020
// (capsule), 0.987 (mesh); Müller 1.011, 0.954, 0.934. DFSPH is held to the 5%, Müller's
// solver to 10%: in this tank its figures scatter with the resolution by more than the shape
// does (a box primitive in the cube's place reads 0.937 and 0.915 at 5000 and 10,000; the
// submerged box of SubmergedBox above, 0.965 at 7800 in a deeper tank).
class SubmergedBody : public ::testing::TestWithParam<Case> {};

TEST_P(SubmergedBody, FeelsTheWeightOfTheWaterItDisplaces) {
  const Case c = GetParam();
  SceneDesc scene = default_scene();
  scene.box_size = {0.4f, 0.5f, 0.4f};
  scene.blocks = {FluidBlock{{-0.2f, -0.25f, -0.2f}, {0.2f, 0.1f, 0.2f}, {0, 0, 0}}};
  scene.params.particle_count = 5000;
  scene.params.solver = double(c.solver);
  BodyDesc body;
  body.shape = c.shape;
  const double pi = 3.14159265358979;
  double volume = 0;
  if (c.shape == BodyShape::sphere) {
    body.radius = 0.07f;
    volume = 4.0 / 3.0 * pi * std::pow(0.07, 3);
  } else if (c.shape == BodyShape::mesh) {  // a cube of 0.12 m, turned off every axis
    body.mesh = body_tests::cube_mesh(0);
    body.mesh_path = "cube";
    body.scale = 0.06f;
    body.orientation =
        Eigen::Quaternionf(Eigen::AngleAxisf(0.5f, Eigen::Vector3f(1, 1, 0.3f).normalized()));
    volume = std::pow(0.12, 3);
  } else {
    body.radius = 0.05f;
    body.half_length = 0.06f;
    volume = 4.0 / 3.0 * pi * std::pow(0.05, 3) + pi * 0.05 * 0.05 * 0.12;
  }
  body.position = {0, -0.08f, 0};
  scene.bodies = {body};
  Simulation sim(scene);
  double sum = 0;
  int samples = 0;
  while (sim.time() < 1.6) {
    ASSERT_EQ(sim.step().body_inside, 0);
    if (sim.time() < 0.8) continue;
    sum += sim.body_forces()[0].force.y();
    ++samples;
  }
  const double ratio = sum / samples / (scene.params.rest_density * scene.params.gravity * volume);
  std::printf("%s %s: force / (rho0 g V) = %.4f (d %.4f m)\n",
              std::string(to_string(c.shape)).c_str(), solver_name(c.solver), ratio, sim.spacing());
  EXPECT_NEAR(ratio, 1.0, c.solver == Solver::dfsph ? 0.05 : 0.10);
}

INSTANTIATE_TEST_SUITE_P(Shapes, SubmergedBody,
                         ::testing::Values(Case{BodyShape::sphere, Solver::mueller2003},
                                           Case{BodyShape::sphere, Solver::dfsph},
                                           Case{BodyShape::capsule, Solver::mueller2003},
                                           Case{BodyShape::capsule, Solver::dfsph},
                                           Case{BodyShape::mesh, Solver::mueller2003},
                                           Case{BodyShape::mesh, Solver::dfsph}),
                         case_name);

}  // namespace
}  // namespace sph
