// Solid bodies without flow: the mesh reader (sph/mesh_io.h), the shapes' signed distances and
// the boundary particles' sampling (bodies.h), and validate_scene's checks of bodies.
#include <gtest/gtest.h>

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>

#include "bodies.h"
#include "fluid_fill.h"
#include "sph/mesh_io.h"
#include "sph/scene.h"

namespace sph {
namespace {

// The unit cube [0, 1]^3 as 12 outward-wound triangles.
struct Tri {
  Eigen::Vector3f a, b, c;
};
std::vector<Tri> cube_triangles() {
  const Eigen::Vector3f v[8] = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0},
                                {0, 0, 1}, {1, 0, 1}, {1, 1, 1}, {0, 1, 1}};
  const int f[12][3] = {{0, 3, 2}, {0, 2, 1}, {4, 5, 6}, {4, 6, 7}, {0, 1, 5}, {0, 5, 4},
                        {2, 3, 7}, {2, 7, 6}, {1, 2, 6}, {1, 6, 5}, {0, 4, 7}, {0, 7, 3}};
  std::vector<Tri> out;
  for (const auto& t : f) out.push_back({v[t[0]], v[t[1]], v[t[2]]});
  return out;
}

std::string ascii_stl(const std::vector<Tri>& tris) {
  std::string s = "solid cube\n";
  for (const Tri& t : tris) {
    s += "  facet normal 0 0 0\n    outer loop\n";
    for (const auto* p : {&t.a, &t.b, &t.c})
      s += "      vertex " + std::to_string(p->x()) + " " + std::to_string(p->y()) + " " +
           std::to_string(p->z()) + "\n";
    s += "    endloop\n  endfacet\n";
  }
  return s + "endsolid cube\n";
}

std::string binary_stl(const std::vector<Tri>& tris) {
  std::string s(80, ' ');
  const std::uint32_t n = std::uint32_t(tris.size());
  s.append(reinterpret_cast<const char*>(&n), 4);
  for (const Tri& t : tris) {
    const float normal[3] = {0, 0, 0};
    s.append(reinterpret_cast<const char*>(normal), 12);
    for (const auto* p : {&t.a, &t.b, &t.c}) s.append(reinterpret_cast<const char*>(p->data()), 12);
    s.append(2, '\0');
  }
  return s;
}

const char* kCubeObj = R"(# unit cube
v 0 0 0
v 1 0 0
v 1 1 0
v 0 1 0
v 0 0 1
v 1 0 1
v 1 1 1
v 0 1 1
f 1 4 3 2
f 5 6 7 8
f 1/1 2/1 6/1 5/1
f 3//1 4//1 8//1 7//1
f -7 -6 -2 -3
f 1 5 8 4
)";

class TempDir {
 public:
  TempDir() {
    path_ = std::filesystem::temp_directory_path() /
            ("sph_bodies_test_" + std::to_string(::getpid()) + "_" +
             ::testing::UnitTest::GetInstance()->current_test_info()->name());
    std::filesystem::create_directories(path_);
  }
  ~TempDir() { std::filesystem::remove_all(path_); }
  std::string write(const std::string& name, const std::string& bytes) const {
    const auto p = path_ / name;
    std::ofstream(p, std::ios::binary) << bytes;
    return p.string();
  }

 private:
  std::filesystem::path path_;
};

std::string mesh_error(const std::string& path) {
  try {
    read_mesh_file(path);
  } catch (const MeshError& e) {
    return e.what();
  }
  return "";
}

TEST(MeshIo, AsciiAndBinaryStlAndObjGiveTheClosedUnitCube) {
  TempDir dir;
  for (const std::string& path : {dir.write("cube.stl", ascii_stl(cube_triangles())),
                                  dir.write("cube_binary.STL", binary_stl(cube_triangles())),
                                  dir.write("cube.obj", kCubeObj)}) {
    SCOPED_TRACE(path);
    const TriangleMesh mesh = read_mesh_file(path);
    EXPECT_EQ(mesh.vertices.size(), 8u);  // STL's per-facet vertices welded
    EXPECT_EQ(mesh.triangles.size(), 12u);
    EXPECT_NEAR(enclosed_volume(mesh), 1.0, 1e-6);
  }
}

TEST(MeshIo, InsideOutMeshIsTurnedRound) {
  auto tris = cube_triangles();
  for (Tri& t : tris) std::swap(t.b, t.c);
  TriangleMesh mesh = read_stl(ascii_stl(tris), "inverted");
  check_closed(mesh, "inverted");
  EXPECT_NEAR(enclosed_volume(mesh), 1.0, 1e-6);
}

TEST(MeshIo, BadMeshesAreRefusedWithTheReason) {
  TempDir dir;
  auto open = cube_triangles();
  open.pop_back();  // one face half gone
  std::string e = mesh_error(dir.write("open.stl", ascii_stl(open)));
  EXPECT_NE(e.find("not closed"), std::string::npos) << e;
  EXPECT_NE(e.find("open.stl"), std::string::npos) << e;
  e = mesh_error(dir.write("open.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n"));
  EXPECT_NE(e.find("not closed"), std::string::npos) << e;
  e = mesh_error(dir.write("empty.obj", "v 0 0 0\nv 1 0 0\nv 2 0 0\nf 1 2 3\n"));  // degenerate
  EXPECT_NE(e.find("no triangles"), std::string::npos) << e;
  e = mesh_error(dir.write("nothing.stl", "solid nothing\nendsolid nothing\n"));
  EXPECT_NE(e.find("no facets"), std::string::npos) << e;
  e = mesh_error(dir.write("text.stl", "hello world\n"));
  EXPECT_NE(e.find("not an STL file"), std::string::npos) << e;
  e = mesh_error(dir.write("prose.obj", "Once upon a time\n"));
  EXPECT_NE(e.find("not an OBJ statement"), std::string::npos) << e;
  e = mesh_error(dir.write("cube.ply", ascii_stl(cube_triangles())));
  EXPECT_NE(e.find("not a mesh file"), std::string::npos) << e;
  e = mesh_error(dir.write("range.obj", "v 0 0 0\nf 1 2 3\n"));
  EXPECT_NE(e.find("out of range"), std::string::npos) << e;
  e = mesh_error("/dev/zero");  // never ends: refused before reading
  EXPECT_NE(e.find("not a regular file"), std::string::npos) << e;
  e = mesh_error("/nonexistent/mesh.stl");
  EXPECT_NE(e.find("cannot open"), std::string::npos) << e;
  // Two cubes sharing an edge's direction: not a simple closed surface.
  auto twice = cube_triangles();
  const auto copy = twice;
  twice.insert(twice.end(), copy.begin(), copy.end());
  e = mesh_error(dir.write("twice.stl", ascii_stl(twice)));
  EXPECT_NE(e.find("appears twice"), std::string::npos) << e;
}

TEST(BodyGeometry, SignedDistancesOfTheShapes) {
  BodyDesc box;
  box.shape = BodyShape::box;
  box.half_extents = {0.1f, 0.2f, 0.3f};
  const BodyGeometry b(box, 0.01f);
  EXPECT_NEAR(b.distance({0, 0, 0}), -0.1f, 1e-6f);
  EXPECT_NEAR(b.distance({0.15f, 0, 0}), 0.05f, 1e-6f);
  EXPECT_NEAR(b.distance({0.13f, 0.24f, 0}), 0.05f, 1e-6f);  // off a corner edge: 3-4-5
  BodyDesc capsule;
  capsule.shape = BodyShape::capsule;
  capsule.radius = 0.1f;
  capsule.half_length = 0.2f;
  capsule.scale = 2;  // radius 0.2, half length 0.4
  const BodyGeometry c(capsule, 0.01f);
  EXPECT_NEAR(c.distance({0.3f, 0.3f, 0}), 0.1f, 1e-6f);
  EXPECT_NEAR(c.distance({0, 0.7f, 0}), 0.1f, 1e-6f);
  EXPECT_NEAR(c.normal({0, 0.7f, 0}).y(), 1.0f, 1e-3f);
  // The mesh's grid against the exact distance, for the unit cube centred by its vertices.
  BodyDesc mesh;
  mesh.shape = BodyShape::mesh;
  auto cube = std::make_shared<TriangleMesh>();
  for (const Tri& t : cube_triangles())
    for (const auto* p : {&t.a, &t.b, &t.c})
      cube->vertices.push_back(*p - Eigen::Vector3f::Constant(0.5f));
  for (std::uint32_t k = 0; k < 12; ++k) cube->triangles.push_back({3 * k, 3 * k + 1, 3 * k + 2});
  mesh.mesh = cube;
  mesh.scale = 0.2f;
  const BodyGeometry m(mesh, 0.005f);
  for (const Eigen::Vector3f& p :
       {Eigen::Vector3f(0, 0, 0), Eigen::Vector3f(0.09f, 0.02f, 0),
        Eigen::Vector3f(0.12f, 0.03f, -0.05f), Eigen::Vector3f(0.3f, 0, 0)}) {
    SCOPED_TRACE(p.transpose());
    EXPECT_NEAR(m.distance(p), mesh_signed_distance(*cube, 0.2f, p), 0.004f);
    EXPECT_NEAR(
        m.distance(p),
        BodyGeometry(BodyDesc{.shape = BodyShape::box, .half_extents = {0.1f, 0.1f, 0.1f}}, 0)
            .distance(p),
        0.004f);
  }
}

// The boundary particles: inside the shape, no deeper than h, at the fluid's lattice spacing,
// and a full layer of them: a box on the lattice is filled to exactly its volume's count (its
// own lattice, bodies.h: Bodies::sample, is then the fluid's).
TEST(BodySampling, BoundaryParticlesLieInsideAtTheLatticeSpacing) {
  SceneDesc scene = default_scene();
  scene.box_size = {0.4f, 0.6f, 0.4f};
  scene.blocks = {FluidBlock{{-0.2f, -0.3f, -0.2f}, {0.2f, 0.1f, 0.2f}, {0, 0, 0}}};
  BodyDesc box;
  box.shape = BodyShape::box;
  box.half_extents = {0.06f, 0.1f, 0.06f};
  box.position = {0, -0.1f, 0};
  BodyDesc sphere;
  sphere.shape = BodyShape::sphere;
  sphere.radius = 0.07f;
  sphere.position = {0.12f, 0.02f, 0.12f};  // clear of the box
  scene.bodies = {box, sphere};
  const FluidLattice lattice = fill_fluid(scene, 8000);
  const float d = lattice.spacing, h = 2 * d;
  ASSERT_NEAR(d, 0.02f, 1e-5f);
  Bodies bodies;
  bodies.build(scene, lattice.cell, h);
  ASSERT_EQ(bodies.body_count(), 2u);
  // The box: 6 x 10 x 6 cells, all within h = 2 d of a face except the 2 x 6 x 2 core.
  const auto in_box = bodies.boundary_particles(0);
  EXPECT_EQ(in_box.size(), 6u * 10u * 6u - 2u * 6u * 2u);
  for (const auto& p : in_box) {
    const Eigen::Vector3f q = (p - box.position).cwiseAbs();
    EXPECT_TRUE((q.array() < box.half_extents.array()).all()) << p.transpose();
    // On the fluid's lattice: -0.2 + (i + 1/2) d.
    for (int a = 0; a < 3; ++a) {
      const float u = (p[a] + 0.5f * scene.box_size[a]) / d - 0.5f;
      EXPECT_NEAR(u, std::round(u), 1e-3f);
    }
  }
  // The outer layer at d/2 inside every face.
  float highest = -1;
  for (const auto& p : in_box) highest = std::max(highest, p.y());
  EXPECT_NEAR(highest, box.position.y() + box.half_extents.y() - 0.5f * d, 1e-5f);
  // The sphere (Bodies::sample_layers): every particle inside, none deeper than h, two layers
  // of it (h = 2 d), the outer one at the centroid radius of the shell r - d .. r, neighbours
  // about d apart, and the volumes of all of them that of the shell r - 2 d .. r.
  const auto in_sphere = bodies.boundary_particles(1);
  const auto sphere_volumes = bodies.boundary_volumes(1);
  ASSERT_EQ(in_sphere.size(), sphere_volumes.size());
  const float r = sphere.radius;
  const double pi = 3.14159265358979;
  const auto shell = [&](double outer, double inner) {
    return 4.0 / 3.0 * pi * (std::pow(outer, 3) - std::pow(inner, 3));
  };
  const double outer_layer =
      0.75 * (std::pow(r, 4) - std::pow(r - d, 4)) / (std::pow(r, 3) - std::pow(r - d, 3));
  double volume = 0;
  int outer_count = 0;
  for (std::size_t i = 0; i < in_sphere.size(); ++i) {
    const float s = (in_sphere[i] - sphere.position).norm();
    EXPECT_LT(s, r);
    EXPECT_GE(s, r - h - 1e-6f);
    volume += sphere_volumes[i];
    if (s > r - d) {
      EXPECT_NEAR(s, outer_layer, 1e-5);
      ++outer_count;
    }
  }
  EXPECT_NEAR(volume / shell(r, r - h), 1.0, 1e-5);
  // Each piece about a cell: the outer shell holds round(its volume / d^3) of them.
  EXPECT_EQ(outer_count, std::lround(shell(r, r - d) / std::pow(d, 3)));
  for (std::size_t i = 0; i < in_sphere.size(); i += 7) {
    float nearest = 1e9f;
    for (std::size_t j = 0; j < in_sphere.size(); ++j)
      if (j != i) nearest = std::min(nearest, (in_sphere[i] - in_sphere[j]).norm());
    EXPECT_GT(nearest, 0.5f * d);
    EXPECT_LT(nearest, 1.3f * d);
  }
  // The fluid lattice loses exactly the points inside the box (its faces on lattice points'
  // cells) and those inside the sphere or within 0.35 d of it (Bodies::remove_fluid_inside).
  FluidLattice fluid = fill_fluid(scene, 8000);
  const std::size_t before = fluid.position.size();
  bodies.remove_fluid_inside(fluid.position, fluid.velocity);
  EXPECT_EQ(
      before - fluid.position.size(), 6u * 10u * 6u + [&] {
        std::size_t inside = 0;
        for (const auto& p : fill_fluid(scene, 8000).position)
          inside += (p - sphere.position).norm() < r + 0.35f * d;
        return inside;
      }());
}

// A capsule's layers (Bodies::sample_layers) hold the volume of its shell h deep, inside it and
// none deeper than h, under both the ends and the side alike.
TEST(BodySampling, CapsuleLayersHoldTheirShellsVolume) {
  SceneDesc scene = default_scene();
  scene.box_size = {0.4f, 0.6f, 0.4f};
  scene.blocks = {FluidBlock{{-0.2f, -0.3f, -0.2f}, {0.2f, 0.1f, 0.2f}, {0, 0, 0}}};
  BodyDesc capsule;
  capsule.shape = BodyShape::capsule;
  capsule.radius = 0.05f;
  capsule.half_length = 0.08f;
  capsule.position = {0, -0.1f, 0};
  scene.bodies = {capsule};
  const FluidLattice lattice = fill_fluid(scene, 8000);
  const float d = lattice.spacing, h = 2 * d;
  Bodies bodies;
  bodies.build(scene, lattice.cell, h);
  const auto points = bodies.boundary_particles(0);
  const auto volumes = bodies.boundary_volumes(0);
  const BodyGeometry g(capsule, 0);
  double total = 0, ends = 0;
  for (std::size_t i = 0; i < points.size(); ++i) {
    const Eigen::Vector3f local = points[i] - capsule.position;
    const float s = g.distance(local);
    EXPECT_LT(s, 0);
    EXPECT_GE(s, -h - 1e-6f);
    total += volumes[i];
    if (std::abs(local.y()) > capsule.half_length) ends += volumes[i];
  }
  const double pi = 3.14159265358979, r = capsule.radius, l = 2 * capsule.half_length;
  const double side = pi * (r * r - (r - h) * (r - h)) * l;
  const double caps = 4.0 / 3.0 * pi * (std::pow(r, 3) - std::pow(r - h, 3));
  EXPECT_NEAR(total / (side + caps), 1.0, 1e-5);
  EXPECT_NEAR(ends / caps, 1.0, 1e-5);
}

// A box whose faces run through the fluid's lattice points (half edges of 3.5 d about a cell
// centre): the fluid points on each face are removed on every side alike, so the body and the
// fluid left beside it are mirror images across the box's planes of symmetry. Split by
// round-off, one face kept its fluid and another lost it: a floating box was pushed sideways by
// 14 N (its weight 19 N) and tipped (bodies.h: Bodies::face_tolerance).
TEST(BodySampling, FacesThroughLatticePointsAreSeededAlikeOnEverySide) {
  SceneDesc scene = default_scene();
  scene.box_size = {0.4f, 0.6f, 0.4f};
  scene.blocks = {FluidBlock{{-0.2f, -0.3f, -0.2f}, {0.2f, 0.1f, 0.2f}, {0, 0, 0}}};
  FluidLattice lattice = fill_fluid(scene, 8000);
  const float d = lattice.spacing, h = 2 * d;
  ASSERT_NEAR(d, 0.02f, 1e-5f);
  BodyDesc box;
  box.shape = BodyShape::box;
  box.kind = BodyKind::dynamic;
  box.density = 500;
  box.half_extents = {3.5f * d, 2.5f * d, 3.5f * d};  // faces at +-0.07, +-0.05 about y = -0.1
  box.position = {0, -0.1f, 0};
  scene.bodies = {box};
  Bodies bodies;
  bodies.build(scene, lattice.cell, h);
  bodies.remove_fluid_inside(lattice.position, lattice.velocity);
  const auto boundary = bodies.boundary_particles(0);
  // Mirror images across x = 0, z = 0 and the box's mid-plane y = -0.1: as many points on
  // either side of each.
  const auto balanced = [&](const std::vector<Eigen::Vector3f>& points, const char* what) {
    for (int a = 0; a < 3; ++a) {
      int above = 0, below = 0;
      for (const auto& p : points) {
        const float u = p[a] - box.position[a];
        if (std::abs(u) > 1e-4f * d) (u > 0 ? above : below)++;
      }
      EXPECT_EQ(above, below) << what << ", axis " << a;
    }
  };
  balanced(boundary, "boundary particles");
  std::vector<Eigen::Vector3f> near;  // the fluid within 2 h of the box (between lattice points)
  for (const auto& p : lattice.position)
    if (((p - box.position).cwiseAbs() - box.half_extents).maxCoeff() < 2 * h + 0.5f * d)
      near.push_back(p);
  balanced(near, "fluid");
  // The body's own lattice puts its outer layer d/2 inside the faces, half a cell off the
  // fluid's on every axis; the fluid on the faces is gone, its first layer a spacing outside
  // them: the nearest pair is (1.5, 0.5, 0.5) d apart.
  float closest = 1e9f;
  for (const auto& f : near)
    for (const auto& b : boundary) closest = std::min(closest, (f - b).norm());
  EXPECT_NEAR(closest, std::sqrt(2.75f) * d, 1e-4f);
  float highest = -1;
  for (const auto& p : boundary) highest = std::max(highest, p.y());
  EXPECT_NEAR(highest, box.position.y() + box.half_extents.y() - 0.5f * d, 1e-5f);
}

// A box whose faces fall between the fluid's lattice points is sampled on its own lattice of
// cells that tile it exactly (bodies.h: Bodies::sample): on every side the outer layer lies half
// its cell inside the face, so the boundary's mass ends at the true face (on the fluid's
// lattice it ended up to d/2 short of the face or beyond it); each boundary particle has its
// cell's volume, and together they have the volume of the shell they fill.
TEST(BodySampling, OffLatticeBoxOwnLatticeEndsAtItsFacesWithItsVolume) {
  SceneDesc scene = default_scene();
  scene.box_size = {0.4f, 0.6f, 0.4f};
  scene.blocks = {FluidBlock{{-0.2f, -0.3f, -0.2f}, {0.2f, 0.1f, 0.2f}, {0, 0, 0}}};
  const FluidLattice lattice = fill_fluid(scene, 8000);
  const float d = lattice.spacing, h = 2 * d;
  ASSERT_NEAR(d, 0.02f, 1e-5f);
  BodyDesc box;
  box.shape = BodyShape::box;
  box.half_extents = {0.0537f, 0.0713f, 0.0461f};  // 5.37, 7.13, 4.61 spacings across
  box.position = {0.013f, -0.0917f, -0.007f};
  BodyDesc thin = box;  // thinner than 2 h on every axis: filled through
  thin.half_extents = {0.0337f, 0.0291f, 0.0389f};
  thin.position = {-0.1f, 0.0443f, 0.1f};
  scene.bodies = {box, thin};
  Bodies bodies;
  bodies.build(scene, lattice.cell, h);
  for (std::size_t b = 0; b < 2; ++b) {
    const BodyDesc& body = scene.bodies[b];
    const auto points = bodies.boundary_particles(b);
    const auto volumes = bodies.boundary_volumes(b);
    ASSERT_EQ(points.size(), volumes.size());
    ASSERT_FALSE(points.empty());
    Eigen::Vector3f cell;  // the layers' spacing per axis: the smallest gap between coordinates
    for (int a = 0; a < 3; ++a) {
      std::vector<float> u;
      for (const auto& p : points) u.push_back(p[a]);
      std::sort(u.begin(), u.end());
      float gap = 1e9f;
      for (std::size_t k = 1; k < u.size(); ++k)
        if (u[k] - u[k - 1] > 1e-4f * d) gap = std::min(gap, u[k] - u[k - 1]);
      cell[a] = gap;
      // A whole number of cells across, about the fluid's spacing.
      const float across = 2 * body.half_extents[a] / gap;
      EXPECT_NEAR(across, std::round(across), 1e-3f) << "body " << b << ", axis " << a;
      EXPECT_GT(gap, 0.66f * d);
      EXPECT_LT(gap, 1.5f * d);
      // The outer layer half a cell inside each face: the boundary's extent ends at the face.
      const float face_hi = body.position[a] + body.half_extents[a];
      const float face_lo = body.position[a] - body.half_extents[a];
      EXPECT_NEAR(u.back() + 0.5f * gap, face_hi, 1e-3f * d) << "body " << b << ", axis " << a;
      EXPECT_NEAR(u.front() - 0.5f * gap, face_lo, 1e-3f * d) << "body " << b << ", axis " << a;
    }
    double total = 0;
    for (const float v : volumes) {
      EXPECT_NEAR(v, cell.prod(), 1e-4f * cell.prod());
      total += v;
    }
    const Eigen::Vector3d half = body.half_extents.cast<double>();
    if (b == 1) {
      // Filled through: the box's own volume.
      EXPECT_NEAR(total, 8 * half.prod(), 1e-4 * 8 * half.prod());
    } else {
      // A shell between h - a/2 and h + a/2 thick (whole layers within h of a face).
      const auto shell = [&](double t) {
        return 8 * half.prod() - 8 * (half - Eigen::Vector3d::Constant(t)).cwiseMax(0).prod();
      };
      const double a = cell.maxCoeff();
      EXPECT_GT(total, shell(h - 0.5 * a));
      EXPECT_LT(total, shell(h + 0.5 * a));
    }
  }
}

TEST(BodyValidation, ErrorsNameTheField) {
  const auto error_of = [](const BodyDesc& body) {
    SceneDesc scene = default_scene();
    scene.bodies = {body};
    return validate_scene(scene);
  };
  BodyDesc ok;
  ok.shape = BodyShape::sphere;
  ok.radius = 0.1f;
  EXPECT_EQ(error_of(ok), "");
  BodyDesc b = ok;
  b.radius = NAN;
  EXPECT_NE(error_of(b).find("bodies[0].radius"), std::string::npos) << error_of(b);
  b = ok;
  b.radius = 0;
  EXPECT_NE(error_of(b).find("bodies[0].radius"), std::string::npos);
  b = ok;
  b.position = {0.45f, 0, 0};
  EXPECT_NE(error_of(b).find("outside the box"), std::string::npos) << error_of(b);
  b = ok;
  b.density = 0.0f;
  EXPECT_NE(error_of(b).find("bodies[0].density"), std::string::npos);
  b = ok;
  b.kind = BodyKind::dynamic;
  EXPECT_NE(error_of(b).find("bodies[0].density: a dynamic body needs a density"),
            std::string::npos);
  b.density = 500.0f;
  EXPECT_EQ(error_of(b), "");
  b = ok;
  b.shape = BodyShape::mesh;
  EXPECT_NE(error_of(b).find("no triangles"), std::string::npos);
  b = ok;
  b.shape = BodyShape::box;
  b.half_extents = {0.1f, -0.1f, 0.1f};
  EXPECT_NE(error_of(b).find("bodies[0].half_extents"), std::string::npos);
  // A box turned 45 degrees reaches further than its half extents.
  b = ok;
  b.shape = BodyShape::box;
  b.half_extents = {0.3f, 0.1f, 0.1f};
  b.position = {0.15f, 0, 0};
  EXPECT_EQ(error_of(b), "");
  b.orientation = Eigen::Quaternionf(Eigen::AngleAxisf(0.785f, Eigen::Vector3f::UnitZ()));
  b.position = {0.25f, 0.2f, 0};  // its corner at x = 0.25 + 0.4 cos 45 = 0.53
  EXPECT_NE(error_of(b).find("outside the box"), std::string::npos);
}

}  // namespace
}  // namespace sph
