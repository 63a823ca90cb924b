// Round trips of the compact mesh (common/compact_codec.h, "Meshes"; common/compact_frame.h) at
// its edges: normals along the axes and on the octahedron's fold, vertices on the walls of a
// turned box, index jumps of either sign, no triangles, a real marching-cubes mesh; and refusal
// of corrupt, truncated or foreign meshes with a message.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <random>
#include <vector>

#include "codec.h"
#include "compact_frame.h"
#include "sph/surface_mesh.h"
#include "topics.h"

namespace sph::net {
namespace {

float angle(const float* a, const float* b) {
  const Eigen::Vector3f u(a[0], a[1], a[2]), v(b[0], b[1], b[2]);
  return std::atan2(u.cross(v).norm(), u.dot(v));
}

std::vector<float> test_normals() {
  std::vector<Eigen::Vector3f> dirs;
  // The axes, the octahedron's edges and its fold (z = 0), and the corners' diagonals.
  for (int k = 0; k < 3; ++k)
    for (float s : {-1.0f, 1.0f}) {
      Eigen::Vector3f e = Eigen::Vector3f::Zero();
      e[k] = s;
      dirs.push_back(e);
    }
  for (float a : {-1.0f, 0.0f, 1.0f})
    for (float b : {-1.0f, 0.0f, 1.0f})
      for (float c : {-1.0f, -1e-7f, 0.0f, 1e-7f, 1.0f})
        if (a || b || c) dirs.push_back(Eigen::Vector3f(a, b, c));
  std::mt19937 rng(7);
  std::normal_distribution<float> g;
  for (int i = 0; i < 5000; ++i) dirs.push_back(Eigen::Vector3f(g(rng), g(rng), g(rng)));
  std::vector<float> out;
  for (auto& d : dirs) {
    d.normalize();
    out.insert(out.end(), {d.x(), d.y(), d.z()});
  }
  return out;
}

TEST(CompactMesh, OctahedralNormalsStayWithinTheirBound) {
  const std::vector<float> normals = test_normals();
  const std::string bytes = encode_normals(normals);
  std::vector<float> back;
  const auto err = decode_normals(bytes, normals.size() / 3, back);
  ASSERT_FALSE(err) << *err;
  ASSERT_EQ(back.size(), normals.size());
  float worst = 0, worst_len = 0;
  for (std::size_t i = 0; i < normals.size(); i += 3) {
    worst = std::max(worst, angle(&normals[i], &back[i]));
    const float len =
        std::sqrt(back[i] * back[i] + back[i + 1] * back[i + 1] + back[i + 2] * back[i + 2]);
    worst_len = std::max(worst_len, std::abs(len - 1));
  }
  EXPECT_LE(worst, kNormalErrorBound) << "radians";
  EXPECT_LE(worst_len, 1e-6f);
  // Directions on either side of the fold keep the sign of z.
  for (float z : {-1e-3f, 1e-3f}) {
    const float n[3] = {0.6f, -0.8f * std::sqrt(1 - z * z / 0.64f), z};
    std::int16_t q[2];
    float m[3];
    oct_encode(n, q);
    oct_decode(q, m);
    EXPECT_LE(angle(n, m), kNormalErrorBound);
  }
}

TEST(CompactMesh, IndicesRoundTripWithJumpsOfEitherSign) {
  const std::size_t vertices = 4'000'000'000u;
  std::vector<std::uint32_t> idx = {0, 3'999'999'999u, 1, 2, 2, 3'000'000'000u, 5, 0};
  std::mt19937 rng(3);
  for (int i = 0; i < 3000; ++i) idx.push_back(static_cast<std::uint32_t>(rng() % vertices));
  std::vector<std::uint32_t> back;
  const auto err = decode_indices(encode_indices(idx), idx.size(), vertices, back);
  ASSERT_FALSE(err) << *err;
  EXPECT_EQ(back, idx);
}

TEST(CompactMesh, AnIndexNamingNoVertexIsRefused) {
  const std::vector<std::uint32_t> idx = {0, 1, 2, 2, 3, 4};
  std::vector<std::uint32_t> back;
  const auto err = decode_indices(encode_indices(idx), idx.size(), 4, back);
  ASSERT_TRUE(err);
  EXPECT_NE(err->find("names no vertex"), std::string::npos) << *err;
  EXPECT_TRUE(back.empty());
}

// A marching-cubes mesh of a block of particles in a turned box, touching two walls.
struct Sample {
  SurfaceMesh mesh;
  SurfaceMeshSettings settings;
};
Sample sample_mesh() {
  Sample s;
  const float d = 0.02f;
  s.settings.spacing = d;
  s.settings.support_radius = 2 * d;
  s.settings.grid_spacing = d;
  s.settings.box_size = {0.5f, 0.4f, 0.3f};
  s.settings.orientation =
      Eigen::Quaternionf(Eigen::AngleAxisf(0.7f, Eigen::Vector3f(1, 2, 3).normalized()));
  std::vector<float> xyz;
  for (int i = 0; i < 12; ++i)
    for (int j = 0; j < 9; ++j)
      for (int k = 0; k < 8; ++k) {
        // From the box's -x and -z walls inwards (half a spacing off them).
        const Eigen::Vector3f p(-0.25f + (i + 0.5f) * d, -0.1f + j * d, -0.15f + (k + 0.5f) * d);
        const Eigen::Vector3f w = s.settings.orientation * p;
        xyz.insert(xyz.end(), {w.x(), w.y(), w.z()});
      }
  SurfaceMesher mesher;
  mesher.build(xyz.data(), xyz.size() / 3, s.settings, s.mesh);
  return s;
}

v1::CompactMeshFrame encode(const Sample& s) {
  v1::CompactMeshFrame f;
  f.set_frame(11);
  f.set_sim_time(0.5);
  const Eigen::Quaternionf& q = s.settings.orientation;
  for (float v : {q.w(), q.x(), q.y(), q.z()}) f.add_orientation(v);
  for (int k = 0; k < 3; ++k) f.add_box_size(s.settings.box_size[k]);
  f.set_mesh_ms(3.5);
  encode_compact_mesh(s.mesh.vertices, s.mesh.normals, s.mesh.indices, s.settings.grid_spacing, f);
  return f;
}

TEST(CompactMesh, AMeshInATurnedBoxRoundTrips) {
  const Sample s = sample_mesh();
  ASSERT_GT(s.mesh.triangle_count(), 100u);
  const v1::CompactMeshFrame f = encode(s);
  v1::MeshFrame out;
  const auto err = decode_compact_mesh(f, out);
  ASSERT_FALSE(err) << *err;
  ASSERT_EQ(out.vertex_count(), s.mesh.vertex_count());
  ASSERT_EQ(out.triangle_count(), s.mesh.triangle_count());
  EXPECT_EQ(out.frame(), 11u);
  EXPECT_EQ(out.mesh_ms(), 3.5);
  const auto* v = reinterpret_cast<const float*>(out.vertices().data());
  const auto* n = reinterpret_cast<const float*>(out.normals().data());
  const auto* idx = reinterpret_cast<const std::uint32_t*>(out.indices().data());
  const BoxFrame box = box_of(f.box_size(), f.orientation());
  const float bound = position_error_bound(box, f.vertex_step());
  float worst_v = 0, worst_n = 0;
  for (std::size_t i = 0; i < s.mesh.vertices.size(); ++i)
    worst_v = std::max(worst_v, std::abs(v[i] - s.mesh.vertices[i]));
  for (std::size_t i = 0; i < s.mesh.normals.size(); i += 3)
    worst_n = std::max(worst_n, angle(&s.mesh.normals[i], n + i));
  EXPECT_LE(worst_v, bound);
  EXPECT_LE(worst_n, kNormalErrorBound);
  EXPECT_TRUE(std::equal(s.mesh.indices.begin(), s.mesh.indices.end(), idx));
  // And it is smaller than the float32 arrays (12 + 12 bytes a vertex, 12 a triangle).
  const std::size_t plain = 24 * s.mesh.vertex_count() + 12 * s.mesh.triangle_count();
  const std::size_t compact = f.vertices().size() + f.normals().size() + f.indices().size();
  EXPECT_LT(compact * 3, plain) << compact << " bytes against " << plain;
}

TEST(CompactMesh, AnEmptyMeshRoundTrips) {
  v1::CompactMeshFrame f;
  for (int k = 0; k < 3; ++k) f.add_box_size(1);
  encode_compact_mesh({}, {}, {}, 0.01f, f);
  v1::MeshFrame out;
  const auto err = decode_compact_mesh(f, out);
  ASSERT_FALSE(err) << *err;
  EXPECT_EQ(out.vertex_count(), 0u);
  EXPECT_EQ(out.triangle_count(), 0u);
}

std::string refusal(const v1::CompactMeshFrame& f) {
  v1::MeshFrame out;
  const auto err = decode_compact_mesh(f, out);
  if (err) {
    EXPECT_EQ(out.vertices().size(), 0u) << "a refused mesh leaves nothing behind";
    EXPECT_EQ(out.indices().size(), 0u);
  }
  return err.value_or("");
}

TEST(CompactMesh, CorruptTruncatedOrForeignMeshesAreRefusedWithAReason) {
  const v1::CompactMeshFrame good = encode(sample_mesh());
  ASSERT_EQ(refusal(good), "");
  const auto expect = [](const std::string& why, const std::string& part) {
    EXPECT_NE(why.find(part), std::string::npos) << "'" << why << "' does not name " << part;
  };

  auto t = good;
  t.mutable_vertices()->resize(good.vertices().size() / 2);
  expect(refusal(t), "vertices");
  t = good;
  t.mutable_normals()->resize(good.normals().size() - 5);
  expect(refusal(t), "normals");
  t = good;
  t.mutable_indices()->resize(good.indices().size() / 3);
  expect(refusal(t), "indices");
  t = good;
  for (std::size_t i = 12; i < t.indices().size(); i += 5) (*t.mutable_indices())[i] ^= 0x3c;
  expect(refusal(t), "indices");
  t = good;
  t.set_normals("no zstd here");
  expect(refusal(t), "not a zstd frame");
  t = good;
  t.set_vertex_count(good.vertex_count() + 1);
  expect(refusal(t), "expected");
  t = good;
  t.set_triangle_count(good.triangle_count() - 1);
  expect(refusal(t), "indices");
  t = good;
  t.set_format_version(kCompactMeshFormatVersion + 1);
  expect(refusal(t), "format version");
  t = good;
  t.clear_box_size();
  expect(refusal(t), "box size");
}

// Bytes flipped at random through every array: each mutated mesh is either refused with a reason
// or decodes into arrays that pass the float checks (counts match, every index names a vertex).
TEST(CompactMesh, MutatedMeshesAreRefusedOrConsistent) {
  const v1::CompactMeshFrame good = encode(sample_mesh());
  std::mt19937 rng(11);
  int refused = 0;
  for (int trial = 0; trial < 600; ++trial) {
    auto t = good;
    std::string* arrays[3] = {t.mutable_vertices(), t.mutable_normals(), t.mutable_indices()};
    std::string& a = *arrays[trial % 3];
    const int flips = 1 + static_cast<int>(rng() % 4);
    for (int f = 0; f < flips && !a.empty(); ++f)
      a[rng() % a.size()] ^= static_cast<char>(1 + rng() % 255);
    if (trial % 7 == 0 && !a.empty()) a.resize(rng() % a.size());
    v1::MeshFrame out;
    const auto err = decode_compact_mesh(t, out);
    if (err) {
      ++refused;
      EXPECT_FALSE(err->empty());
      continue;
    }
    EXPECT_FALSE(check_mesh_frame(out)) << "trial " << trial << ": " << *check_mesh_frame(out);
  }
  EXPECT_GT(refused, 0);
}

}  // namespace
}  // namespace sph::net
