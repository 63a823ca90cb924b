// A dynamic mesh body whose centre of mass is off its origin (bodies.h: Bodies::mass_properties,
// advance): an L-shaped prism written by the test as an OBJ file, its vertices offset from the
// origin. Its mass properties must be about its real centre of mass: spun freely it keeps its
// centre still and its angular momentum (the inertia tensor the test sums over the L itself),
// stood on its foot it stays standing, and in the water no fluid gets inside it.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <string>

#include "bodies.h"
#include "body_test_names.h"
#include "container.h"
#include "sph/mesh_io.h"
#include "sph/simulation.h"

namespace sph {
namespace {

namespace fs = std::filesystem;

// The L: in x-y the hexagon (0,0) (a,0) (a,t) (t,t) (t,a) (0,a), a = 0.12 m, t = 0.04 m, extruded
// over |z| <= 0.03 m, all moved by kOffset. Area 0.008 m^2, centroid (0.044, 0.044).
constexpr float kArm = 0.12f, kThick = 0.04f, kHalfDepth = 0.03f;
const Eigen::Vector3f kOffset(0.05f, 0.02f, 0.0f);
const Eigen::Vector3d kCentre(0.05 + 0.044, 0.02 + 0.044, 0);  // from the areas of the two arms

// Inside the L by more than `depth`, m.
bool inside_l(const Eigen::Vector3f& p, float depth = 0) {
  const Eigen::Vector3f q = p - kOffset;
  if (std::abs(q.z()) > kHalfDepth - depth || q.x() < depth || q.y() < depth) return false;
  return (q.x() <= kArm - depth && q.y() <= kThick - depth) ||
         (q.x() <= kThick - depth && q.y() <= kArm - depth);
}

// Writes the L as an OBJ (caps as hexagons, fanned from their first vertex by the reader, which
// the L's corner at the origin sees whole; sides as quads) and reads it back.
std::shared_ptr<const TriangleMesh> l_mesh() {
  const fs::path dir = fs::temp_directory_path() / ("sph_mesh_centre_" + std::to_string(getpid()));
  fs::create_directories(dir);
  const fs::path file = dir / "l_shape.obj";
  {
    std::ofstream out(file);
    const float xy[6][2] = {{0, 0},           {kArm, 0},      {kArm, kThick},
                            {kThick, kThick}, {kThick, kArm}, {0, kArm}};
    for (const float z : {-kHalfDepth, kHalfDepth})
      for (const auto& v : xy)
        out << "v " << v[0] + kOffset.x() << ' ' << v[1] + kOffset.y() << ' ' << z + kOffset.z()
            << '\n';
    // Bottom 1..6, top 7..12 (1-based); outward: the top counter-clockwise seen from +z.
    out << "f 6 5 4 3 2 1\nf 7 8 9 10 11 12\n";
    for (int i = 0; i < 6; ++i) {
      const int j = (i + 1) % 6;
      out << "f " << i + 1 << ' ' << j + 1 << ' ' << j + 7 << ' ' << i + 7 << '\n';
    }
  }
  auto mesh = std::make_shared<TriangleMesh>(read_mesh_file(file.string()));
  fs::remove_all(dir);
  return mesh;
}

BodyDesc l_body(const Eigen::Vector3f& at, BodyKind kind) {
  BodyDesc b;
  b.shape = BodyShape::mesh;
  b.kind = kind;
  b.mesh = l_mesh();
  b.position = at;
  if (kind == BodyKind::dynamic) b.density = 1000;
  return b;
}

// The L's inertia tensor about its centre of mass per unit density, summed over a fine lattice of
// its own shape (independent of the code's tetrahedra).
Eigen::Matrix3d l_inertia() {
  const double step = 0.001, cell = step * step * step;
  Eigen::Matrix3d second = Eigen::Matrix3d::Zero();
  for (double x = step / 2; x < kArm; x += step)
    for (double y = step / 2; y < kArm; y += step)
      for (double z = -kHalfDepth + step / 2; z < kHalfDepth; z += step) {
        const Eigen::Vector3d p(x + kOffset.x(), y + kOffset.y(), z);
        if (!inside_l(p.cast<float>())) continue;
        const Eigen::Vector3d r = p - kCentre;
        second += cell * r * r.transpose();
      }
  return second.trace() * Eigen::Matrix3d::Identity() - second;
}

TEST(MeshCentre, MassPropertiesOfTheOffsetL) {
  const Bodies::MassProperties mp = Bodies::mass_properties(l_body({0, 0, 0}, BodyKind::dynamic));
  EXPECT_NEAR(mp.volume, 0.008 * 0.06, 1e-9);
  EXPECT_NEAR((mp.centre - kCentre).norm(), 0, 1e-6);
  const Eigen::Matrix3d expected = l_inertia();
  EXPECT_LT((mp.inertia - expected).norm() / expected.norm(), 0.002) << "code:\n"
                                                                     << mp.inertia << "\nlattice:\n"
                                                                     << expected;
}

// The L alone in a still box without gravity (Bodies::advance, no fluid).
struct FreeL {
  Bodies bodies;
  Container box;
  explicit FreeL(const BodyDesc& l, const Eigen::Vector3f& size = {0.6f, 0.6f, 0.6f}) {
    SceneDesc scene = default_scene();
    scene.box_size = size;
    scene.bodies = {l};
    bodies.build(scene, Eigen::Vector3f::Constant(0.01f), 0.02f);
    box.half_size = 0.5f * size;
  }
};

// Spun about an axis through its centre of mass, without gravity or fluid: the centre stays where
// it is and the angular momentum R I R^T omega (I the lattice's, about the real centre) stays.
// Taken about the origin, the body would swing its centre round the origin; with the inertia
// about the origin, the momentum of the real body would not be kept.
TEST(MeshCentre, SpunAboutItsCentreOfMassItNeitherDriftsNorWobbles) {
  const Eigen::Vector3f omega(1.0f, 0.5f, 3.0f);
  // The origin placed so that the centre of mass is at the box's centre; its velocity is the
  // rotation's about the centre, v_origin = omega x (origin - centre).
  BodyDesc l = l_body(-kCentre.cast<float>(), BodyKind::dynamic);
  l.angular_velocity = omega;
  l.velocity = omega.cross(-kCentre.cast<float>());
  FreeL world(l);
  const Eigen::Matrix3d inertia = l_inertia();
  const auto momentum = [&](const BodyState& s) {
    const Eigen::Matrix3d r = s.orientation.toRotationMatrix().cast<double>();
    return Eigen::Vector3d(r * inertia * r.transpose() * s.angular_velocity.cast<double>());
  };
  const auto centre = [&](const BodyState& s) {
    return Eigen::Vector3d(s.position.cast<double>() +
                           s.orientation.toRotationMatrix().cast<double>() * kCentre);
  };
  const BodyState start = world.bodies.states()[0];
  const Eigen::Vector3d l0 = momentum(start);
  double drift = 0, momentum_change = 0;
  const float dt = 2e-4f;
  for (int k = 0; k < 5000; ++k) {  // 1 s: about half a turn a second
    world.bodies.advance(dt, world.box, world.box, 0);
    const BodyState s = world.bodies.states()[0];
    ASSERT_TRUE(s.position.allFinite() && s.angular_velocity.allFinite());
    drift = std::max(drift, centre(s).norm());
    momentum_change = std::max(momentum_change, (momentum(s) - l0).norm() / l0.norm());
  }
  std::printf(
      "spun L: centre of mass drifted %.2e m at most; angular momentum changed by %.2e "
      "of it at most\n",
      drift, momentum_change);
  EXPECT_LT(drift, 1e-4);
  // Symplectic Euler's explicit gyroscopic term: measured well within 1% over this run.
  EXPECT_LT(momentum_change, 0.01);
}

// Stood upright on its foot (the long arm along x on the floor, the short one up at its end),
// its centre of mass is over the foot (0.044 m from the foot's end, of 0.12): dropped 0.01 m, it
// lands and stays standing. Taken at its origin, 0.05 m beyond the foot's end, the centre would
// hang over empty floor and the L would tip over. It comes to rest upright and does not rock:
// the floor holds it at the corners of its foot (Bodies::contact_velocities), where one impulse
// at the centroid of the points inside, 0.016 m from below its centre of mass, rocked it by
// 0.024 rad.
TEST(MeshCentre, StoodOnItsFootItStaysStanding) {
  const Eigen::Vector3f size(0.6f, 0.4f, 0.4f);
  // Foot's bottom (y = offset) 0.01 m above the floor.
  BodyDesc l = l_body({-0.1f, -0.5f * size.y() + 0.01f - kOffset.y(), 0}, BodyKind::dynamic);
  FreeL world(l, size);
  // The tilt: the angle of the L's own up axis from the world's (a turn about the vertical is no
  // tilt), rad.
  const auto tilt = [](const BodyState& s) {
    return std::acos(std::clamp((s.orientation * Eigen::Vector3f(0, 1, 0)).y(), -1.0f, 1.0f));
  };
  double tilt_low = 1e9, tilt_high = 0, spin = 0;
  for (int k = 0; k < 1500; ++k) {
    world.bodies.advance(1e-3f, world.box, world.box, 9.81f);
    const BodyState s = world.bodies.states()[0];
    ASSERT_TRUE(s.position.allFinite());
    if (k >= 1000) {  // the last 0.5 s
      tilt_low = std::min(tilt_low, double(tilt(s)));
      tilt_high = std::max(tilt_high, double(tilt(s)));
      spin = std::max(spin, double(s.angular_velocity.norm()));
    }
  }
  const BodyState s = world.bodies.states()[0];
  double low = 1e9;
  for (const auto& v : l.mesh->vertices)
    low = std::min(low, double((s.position + s.orientation * v).y()));
  std::printf(
      "standing L: tilt %.2e-%.2e rad over the last 0.5 s, spin up to %.2e rad/s; lowest point "
      "%.5f m (floor %.2f), speed %.2e m/s\n",
      tilt_low, tilt_high, spin, low, -0.5 * size.y(), s.velocity.norm());
  EXPECT_LT(tilt_high, 0.005);            // upright (tipped over would be pi/2)
  EXPECT_LT(tilt_high - tilt_low, 1e-4);  // not rocking
  EXPECT_LT(spin, 1e-3);
  EXPECT_NEAR(low, -0.5 * size.y(), 1e-3);
  EXPECT_LT(s.velocity.norm(), 1e-4);
}

// In the water under both solvers, the dynamic L sinks to the floor: no fluid particle is ever
// inside it (by the L's own shape, not the code's distance), and its boundary particles all lie
// inside the L at its pose (what the viewer draws from the mesh's vertices). The code's own count
// (StepStats::body_inside) holds the projection to the mesh's interpolated distance, which grows
// more slowly than 1 across a face near its edges (Bodies::enforce's secant steps).
class MeshCentreInWater : public ::testing::TestWithParam<Solver> {};

TEST_P(MeshCentreInWater, NoFluidInsideTheSinkingL) {
  SceneDesc scene = default_scene();
  scene.box_size = {0.4f, 0.4f, 0.3f};
  scene.blocks = {FluidBlock{{-0.2f, -0.2f, -0.15f}, {0.2f, 0.02f, 0.15f}, {0, 0, 0}}};
  scene.params.particle_count = 2500;
  scene.params.solver = double(GetParam());
  BodyDesc l = l_body({-0.1f, -0.1f, 0}, BodyKind::dynamic);
  l.density = 2000;
  scene.bodies = {l};
  Simulation sim(scene);
  int inside = 0, inside_code = 0, stray = 0;
  while (sim.time() < 0.6) {
    const StepStats& st = sim.step();
    inside_code += st.body_inside;
    const BodyState s = sim.bodies()[0];
    ASSERT_TRUE(s.position.allFinite() && s.orientation.coeffs().allFinite());
    const Eigen::Quaternionf to_body = s.orientation.conjugate();
    // Deeper than 1 mm: the mesh's distance grid (of 0.01 m here) rounds the L's edges off by
    // less, and the projection puts a particle onto that rounded surface.
    for (const auto& x : sim.particles().position)
      inside += inside_l(to_body * (x - s.position), 1e-3f);
    for (const auto& b : sim.body_boundary_particles(0))
      stray += !inside_l(to_body * (b - s.position));
  }
  const BodyState s = sim.bodies()[0];
  std::printf(
      "%s: L in water: fluid inside %d (the code's count %d), boundary particles outside "
      "the L %d; centre of mass at y %.4f\n",
      GetParam() == Solver::dfsph ? "dfsph" : "mueller2003", inside, inside_code, stray,
      (s.position + s.orientation * kCentre.cast<float>()).y());
  EXPECT_EQ(inside, 0);
  EXPECT_EQ(inside_code, 0);
  EXPECT_EQ(stray, 0);
}

INSTANTIATE_TEST_SUITE_P(Solvers, MeshCentreInWater, body_tests::both_solvers(),
                         body_tests::solver_param_name);

}  // namespace
}  // namespace sph
