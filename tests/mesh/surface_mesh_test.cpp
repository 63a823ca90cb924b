// SurfaceMesher on particle lattices placed by the tests: closedness, volume, normals, the height
// of a flat surface, walls, rotation, determinism across threads and bad input.
#include <gtest/gtest.h>
#include <omp.h>

#include <cmath>
#include <numbers>
#include <random>
#include <stdexcept>

#include "mesh_checks.h"
#include "sph/surface_mesh.h"

namespace sph {
namespace {

constexpr float kSpacing = 0.02f;      // d, m
constexpr float kH = 2.0f * kSpacing;  // h = 2d, as the solver's default support ratio

SurfaceMeshSettings settings(float grid_in_h, const Eigen::Vector3f& box = {1, 1, 1}) {
  SurfaceMeshSettings s;
  s.support_radius = kH;
  s.spacing = kSpacing;
  s.grid_spacing = grid_in_h * kH;
  s.box_size = box;
  return s;
}

SurfaceMesh mesh_of(const std::vector<float>& p, const SurfaceMeshSettings& s) {
  SurfaceMesher mesher;
  SurfaceMesh mesh;
  mesher.build(p.data(), p.size() / 3, s, mesh);
  return mesh;
}

double min_area(const SurfaceMeshSettings& s) {
  return 1e-7 * s.grid_spacing * s.grid_spacing;
}

TEST(SurfaceMesh, NoParticlesGiveAnEmptyMesh) {
  SurfaceMesher mesher;
  SurfaceMesh mesh;
  const auto ball = test::lattice_ball({0, 0, 0}, 0.1f, kSpacing);
  mesher.build(ball.data(), ball.size() / 3, settings(0.5f), mesh);
  ASSERT_GT(mesh.triangle_count(), 0u);
  mesher.build(nullptr, 0, settings(0.5f), mesh);  // the same mesh object, reused: cleared
  EXPECT_EQ(mesh.vertex_count(), 0u);
  EXPECT_EQ(mesh.triangle_count(), 0u);
  EXPECT_TRUE(mesh.normals.empty());
}

class BallMesh : public ::testing::TestWithParam<float> {};

TEST_P(BallMesh, IsClosedWithTheBallsVolumeAndOutwardNormals) {
  const float r = 0.16f;                                  // 8 d, 4 h
  const Eigen::Vector3f centre(0.013f, -0.021f, 0.007f);  // off the grid's symmetry
  const auto s = settings(GetParam());
  const SurfaceMesh mesh = mesh_of(test::lattice_ball(centre, r, kSpacing), s);
  ASSERT_GT(mesh.triangle_count(), 100u);
  EXPECT_EQ(topology_problem(mesh, min_area(s)), "");

  const double ball = 4.0 / 3.0 * std::numbers::pi * r * r * r;
  const double volume = enclosed_volume(mesh);
  RecordProperty("volume_error_percent", std::to_string(100 * (volume - ball) / ball));
  EXPECT_NEAR(volume, ball, 0.10 * ball) << "a positive volume also means outward winding";

  std::size_t inward = 0, disagree = 0;
  for (std::size_t i = 0; i < mesh.vertex_count(); ++i) {
    const Eigen::Vector3f radial = (mesh_vertex(mesh, i) - centre).normalized();
    inward += mesh_normal(mesh, i).dot(radial) < 0.5f;
  }
  // Vertex normals (field gradient) and face windings agree.
  for (std::size_t t = 0; t < mesh.triangle_count(); ++t) {
    const std::uint32_t* v = &mesh.indices[3 * t];
    const Eigen::Vector3f face = (mesh_vertex(mesh, v[1]) - mesh_vertex(mesh, v[0]))
                                     .cross(mesh_vertex(mesh, v[2]) - mesh_vertex(mesh, v[0]));
    disagree +=
        face.dot(mesh_normal(mesh, v[0]) + mesh_normal(mesh, v[1]) + mesh_normal(mesh, v[2])) <= 0;
  }
  EXPECT_EQ(inward, 0u) << "vertices whose normal is more than 60 degrees off the radius";
  EXPECT_EQ(disagree, 0u) << "triangles wound against their vertex normals";
}

INSTANTIATE_TEST_SUITE_P(GridSpacingInH, BallMesh, ::testing::Values(1.0f, 0.5f, 0.25f));

// The ends of the mesh_spacing parameter's range (0.1 h .. 2 h): coarse or fine, still closed.
TEST(SurfaceMesh, ExtremeGridSpacingsStayClosed) {
  const Eigen::Vector3f box(0.4f, 0.4f, 0.4f);
  const auto ball = test::lattice_ball({0.01f, 0.05f, 0.02f}, 0.1f, kSpacing);
  auto pool = test::lattice_block(-0.5f * box, {0.2f, -0.12f, 0.2f}, kSpacing);
  pool.insert(pool.end(), ball.begin(), ball.end());
  for (float spacing : {0.1f, 2.0f}) {
    const auto s = settings(spacing, box);
    const SurfaceMesh mesh = mesh_of(pool, s);
    EXPECT_GT(mesh.triangle_count(), 0u) << spacing;
    EXPECT_EQ(topology_problem(mesh, min_area(s)), "") << "grid spacing " << spacing << " h";
  }
}

class PoolMesh : public ::testing::TestWithParam<float> {};

// A pool of 12 layers filling the floor of the box: the fluid ends at 12 d above the floor, half a
// spacing above the top layer. The iso level 1/2 must put the top there within h/4.
TEST_P(PoolMesh, TopIsFlatAtTheFluidsHeight) {
  const Eigen::Vector3f box(0.4f, 0.6f, 0.36f);
  const auto s = settings(GetParam(), box);
  const Eigen::Vector3f floor_min = -0.5f * box;
  const float height = floor_min.y() + 12 * kSpacing;
  const auto pool =
      test::lattice_block(floor_min, Eigen::Vector3f(box.x() / 2, height, box.z() / 2), kSpacing);
  const SurfaceMesh mesh = mesh_of(pool, s);
  EXPECT_EQ(topology_problem(mesh, min_area(s)), "");

  std::size_t top = 0;
  float lowest = 1e9f, highest = -1e9f;
  for (std::size_t i = 0; i < mesh.vertex_count(); ++i) {
    if (mesh_normal(mesh, i).y() < 0.5f) continue;  // walls and floor
    // The rim where the top meets a wall blends the two faces' normals.
    const Eigen::Vector3f p = mesh_vertex(mesh, i);
    if (std::abs(p.x()) > 0.5f * box.x() - s.grid_spacing ||
        std::abs(p.z()) > 0.5f * box.z() - s.grid_spacing)
      continue;
    ++top;
    lowest = std::min(lowest, mesh_vertex(mesh, i).y());
    highest = std::max(highest, mesh_vertex(mesh, i).y());
    EXPECT_GT(mesh_normal(mesh, i).y(), 0.99f) << "the top of a pool at rest is flat";
  }
  ASSERT_GT(top, 50u);
  RecordProperty("top_offset_in_h_low", std::to_string((lowest - height) / kH));
  RecordProperty("top_offset_in_h_high", std::to_string((highest - height) / kH));
  EXPECT_NEAR(lowest, height, kH / 4);
  EXPECT_NEAR(highest, height, kH / 4);
  // The mesh is closed along the walls and floor, on them.
  for (std::size_t i = 0; i < mesh.vertex_count(); ++i)
    EXPECT_TRUE((mesh_vertex(mesh, i).cwiseAbs().array() <= 0.5f * box.array() + 1e-5f).all())
        << mesh_vertex(mesh, i).transpose();
}

INSTANTIATE_TEST_SUITE_P(GridSpacingInH, PoolMesh, ::testing::Values(0.5f, 0.25f));

// A wider field kernel (kernel_scale 1.5) smooths the surface; the iso level still puts a flat
// top where the fluid ends, and a ball keeps its volume.
TEST(SurfaceMesh, WiderKernelKeepsTheCalibration) {
  const Eigen::Vector3f box(0.4f, 0.6f, 0.36f);
  auto s = settings(0.5f, box);
  s.kernel_scale = 1.5f;
  const float height = -0.5f * box.y() + 12 * kSpacing;
  const SurfaceMesh pool =
      mesh_of(test::lattice_block(-0.5f * box, {box.x() / 2, height, box.z() / 2}, kSpacing), s);
  EXPECT_EQ(topology_problem(pool, min_area(s)), "");
  std::size_t top = 0;
  for (std::size_t i = 0; i < pool.vertex_count(); ++i) {
    const Eigen::Vector3f p = mesh_vertex(pool, i);
    if (mesh_normal(pool, i).y() < 0.5f || std::abs(p.x()) > 0.5f * box.x() - s.grid_spacing ||
        std::abs(p.z()) > 0.5f * box.z() - s.grid_spacing)
      continue;
    ++top;
    EXPECT_NEAR(p.y(), height, kH / 4);
  }
  EXPECT_GT(top, 50u);

  s.box_size = {1, 1, 1};
  const float r = 0.16f;
  const SurfaceMesh ball = mesh_of(test::lattice_ball({0.01f, 0, 0}, r, kSpacing), s);
  EXPECT_EQ(topology_problem(ball, min_area(s)), "");
  const double volume = 4.0 / 3.0 * std::numbers::pi * r * r * r;
  EXPECT_NEAR(enclosed_volume(ball), volume, 0.10 * volume);
}

// A block in the corner touching three walls: the mesh closes on the walls, its volume is the
// block's, and the faces on a wall face out through it.
TEST(SurfaceMesh, FluidTouchingWallsGivesAClosedMesh) {
  const Eigen::Vector3f box(0.5f, 0.5f, 0.5f);
  const auto s = settings(0.5f, box);
  const Eigen::Vector3f lo = -0.5f * box, hi = lo + Eigen::Vector3f(0.2f, 0.3f, 0.16f);
  const SurfaceMesh mesh = mesh_of(test::lattice_block(lo, hi, kSpacing), s);
  EXPECT_EQ(topology_problem(mesh, min_area(s)), "");
  const double block = double((hi - lo).prod());
  EXPECT_NEAR(enclosed_volume(mesh), block, 0.10 * block);
  std::size_t on_wall = 0;
  for (std::size_t i = 0; i < mesh.vertex_count(); ++i) {
    if (mesh_vertex(mesh, i).x() > lo.x() + 1e-4f) continue;
    ++on_wall;
    EXPECT_LT(mesh_normal(mesh, i).x(), -0.5f) << "the face on the -x wall points out through it";
  }
  EXPECT_GT(on_wall, 20u);
}

// Fluid filling the whole box: the mesh is the box itself.
TEST(SurfaceMesh, FullBoxIsClosedOnTheWalls) {
  const Eigen::Vector3f box(0.3f, 0.2f, 0.24f);
  const auto s = settings(0.5f, box);
  const SurfaceMesh mesh = mesh_of(test::lattice_block(-0.5f * box, 0.5f * box, kSpacing), s);
  EXPECT_EQ(topology_problem(mesh, min_area(s)), "");
  const double volume = double(box.prod());
  EXPECT_NEAR(enclosed_volume(mesh), volume, 0.03 * volume);
}

TEST(SurfaceMesh, RotatedBoxTransformsVerticesAndNormals) {
  const Eigen::Vector3f box(0.6f, 0.5f, 0.4f);
  const auto s = settings(0.5f, box);
  // A ball in the box frame and a block on its floor against a wall.
  auto fluid = test::lattice_ball({0.05f, 0.02f, -0.03f}, 0.12f, kSpacing);
  const auto block =
      test::lattice_block(-0.5f * box, Eigen::Vector3f(-0.1f, -0.1f, 0.2f), kSpacing);
  fluid.insert(fluid.end(), block.begin(), block.end());
  const SurfaceMesh reference = mesh_of(fluid, s);

  auto turned = s;
  turned.orientation =
      Eigen::Quaternionf(Eigen::AngleAxisf(0.7f, Eigen::Vector3f(0.3f, -0.5f, 0.8f).normalized()));
  const SurfaceMesh mesh = mesh_of(test::rotated(fluid, turned.orientation), turned);
  ASSERT_EQ(mesh.vertex_count(), reference.vertex_count());
  ASSERT_EQ(mesh.indices, reference.indices);
  float worst_position = 0, worst_normal = 0;
  for (std::size_t i = 0; i < mesh.vertex_count(); ++i) {
    worst_position =
        std::max(worst_position,
                 (mesh_vertex(mesh, i) - turned.orientation * mesh_vertex(reference, i)).norm());
    worst_normal =
        std::max(worst_normal,
                 (mesh_normal(mesh, i) - turned.orientation * mesh_normal(reference, i)).norm());
  }
  EXPECT_LT(worst_position, 1e-5f);
  EXPECT_LT(worst_normal, 1e-3f);
}

// Random particles at about half the fluid's density: a field full of thin necks, bubbles and
// ambiguous cells. The surface must still be closed and manifold everywhere.
TEST(SurfaceMesh, RandomCloudGivesAClosedManifoldMesh) {
  std::mt19937 rng(12345);
  std::uniform_real_distribution<float> u(-0.15f, 0.15f);
  std::vector<float> cloud;
  for (int i = 0; i < 1700; ++i) cloud.insert(cloud.end(), {u(rng), u(rng) - 0.35f, u(rng)});
  for (float spacing : {0.5f, 0.25f}) {
    const auto s = settings(spacing);
    const SurfaceMesh mesh = mesh_of(cloud, s);
    ASSERT_GT(mesh.triangle_count(), 1000u);
    EXPECT_EQ(topology_problem(mesh, min_area(s)), "") << "grid spacing " << spacing << " h";
  }
}

TEST(SurfaceMesh, SameMeshOnOneThreadAsOnMany) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> u(-0.2f, 0.2f);
  std::vector<float> cloud = test::lattice_ball({0, 0.1f, 0}, 0.15f, kSpacing);
  for (int i = 0; i < 2000; ++i) cloud.insert(cloud.end(), {u(rng), u(rng) - 0.3f, u(rng)});
  const int threads = omp_get_max_threads();
  omp_set_num_threads(1);
  const SurfaceMesh one = mesh_of(cloud, settings(0.25f));
  omp_set_num_threads(std::max(threads, 3));
  const SurfaceMesh many = mesh_of(cloud, settings(0.25f));
  omp_set_num_threads(threads);
  EXPECT_EQ(one.vertices, many.vertices);
  EXPECT_EQ(one.normals, many.normals);
  EXPECT_EQ(one.indices, many.indices);
}

TEST(SurfaceMesh, RefusesBadInputWithAMessage) {
  SurfaceMesher mesher;
  SurfaceMesh mesh;
  const std::vector<float> one{0, 0, 0};
  const auto message = [&](const SurfaceMeshSettings& s, const float* p = nullptr) {
    try {
      mesher.build(p ? p : one.data(), 1, s, mesh);
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  auto s = settings(0.5f);
  s.grid_spacing = 0;
  EXPECT_NE(message(s).find("grid spacing"), std::string::npos);
  s = settings(0.5f);
  s.support_radius = -1;
  EXPECT_NE(message(s).find("support radius"), std::string::npos);
  s = settings(0.5f);
  s.spacing = std::nanf("");
  EXPECT_NE(message(s).find("particle spacing"), std::string::npos);
  s = settings(0.5f);
  s.box_size.y() = 0;
  EXPECT_NE(message(s).find("box size"), std::string::npos);
  s = settings(0.5f);
  s.grid_spacing = 1e-5f;
  EXPECT_NE(message(s).find("coarser"), std::string::npos);
  s = settings(0.5f);
  s.kernel_scale = 0.1f;
  EXPECT_NE(message(s).find("kernel scale"), std::string::npos);
  s = settings(0.5f);
  s.iso_level = 0;
  EXPECT_NE(message(s).find("iso level"), std::string::npos);
  const std::vector<float> bad{0, std::numeric_limits<float>::infinity(), 0};
  EXPECT_NE(message(settings(0.5f), bad.data()).find("particle 0"), std::string::npos);
}

}  // namespace
}  // namespace sph
