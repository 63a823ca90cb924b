// The viewer's body maths (viewer/bodies.h) headless: the pick ray through a pixel meets the world
// point that projects there, rays hit each shape where geometry says (turned by the body's and
// the box's orientation), picking skips static bodies, the drag keeps the body under the cursor
// with the drag's velocity and inside the box, and the State's bodies are read safely.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <numbers>

#include "bodies.h"
#include "camera.h"

namespace sph::viewer {
namespace {

constexpr int kWidth = 640, kHeight = 400;

float distance_to_ray(const Ray& r, const Eigen::Vector3f& p) {
  const Eigen::Vector3f d = p - r.origin;
  return (d - d.dot(r.direction) * r.direction).norm();
}

struct View {
  Camera camera;
  Eigen::Matrix4f view, projection;
  explicit View(CameraPose pose = {}) : camera({}, pose) {
    view = camera.view();
    projection = camera.projection(float(kWidth) / kHeight);
  }
  Ray through(const Eigen::Vector3f& world) const {
    const ScreenPoint s = project_to_pixels(world, projection * view, kWidth, kHeight);
    return pick_ray(view, projection, s.pixel, kWidth, kHeight);
  }
};

BodyModel sphere(std::uint32_t id, const Eigen::Vector3f& at, float radius,
                 const char* kind = "kinematic") {
  BodyModel b;
  b.id = id;
  b.shape = "sphere";
  b.kind = kind;
  b.radius = radius;
  b.position = at;
  return b;
}

TEST(BodyPicking, ThePickRayThroughAPixelMeetsThePointThatProjectsThere) {
  for (float yaw : {0.0f, 40.0f, -130.0f})
    for (float pitch : {20.0f, -35.0f}) {
      const View v(CameraPose{{0.1f, 0.0f, -0.2f}, yaw, pitch, 2.0f});
      for (const Eigen::Vector3f& p : {Eigen::Vector3f(0, 0, 0), Eigen::Vector3f(0.3f, -0.4f, 0.2f),
                                       Eigen::Vector3f(-0.45f, 0.45f, -0.45f)}) {
        const Ray r = v.through(p);
        EXPECT_NEAR(r.direction.norm(), 1.0f, 1e-5f);
        EXPECT_LT(distance_to_ray(r, p), 2e-4f) << "yaw " << yaw << " pitch " << pitch;
        // It starts at the eye's near plane and points away from the eye, towards p.
        EXPECT_GT((p - r.origin).dot(r.direction), 0.0f);
        EXPECT_LT((r.origin - v.camera.eye()).norm(), 0.02f);
      }
    }
  // The picture's centre looks along the camera's forward axis.
  const View v;
  const Ray centre =
      pick_ray(v.view, v.projection, {kWidth / 2.0f, kHeight / 2.0f}, kWidth, kHeight);
  EXPECT_GT(centre.direction.dot(v.camera.forward()), 1.0f - 1e-5f);
}

TEST(BodyPicking, RaysHitEachShapeAtItsSurface) {
  const Eigen::Quaternionf box = Eigen::Quaternionf::Identity();
  const Ray along_x{{-2, 0.05f, 0}, {1, 0, 0}};
  // Sphere of radius 0.2 (0.1 scaled by 2) at x = 0.3: entered at x = 0.3 - sqrt(0.04 - 0.0025).
  BodyModel s = sphere(1, {0.3f, 0, 0}, 0.1f);
  s.scale = 2;
  EXPECT_NEAR(*ray_hit(along_x, s, box), 2.3f - std::sqrt(0.04f - 0.0025f), 1e-5f);
  EXPECT_FALSE(ray_hit(Ray{{-2, 0.25f, 0}, {1, 0, 0}}, s, box)) << "passes above it";
  EXPECT_FALSE(ray_hit(Ray{{-2, 0.05f, 0}, {-1, 0, 0}}, s, box)) << "points away from it";

  // A box turned 90 degrees about z: its long x extent stands along y.
  BodyModel b;
  b.shape = "box";
  b.kind = "kinematic";
  b.half_extents = {0.3f, 0.05f, 0.05f};
  b.orientation = Eigen::AngleAxisf(std::numbers::pi_v<float> / 2, Eigen::Vector3f::UnitZ());
  EXPECT_NEAR(*ray_hit(Ray{{-2, 0.25f, 0}, {1, 0, 0}}, b, box), 2 - 0.05f, 1e-5f);
  EXPECT_FALSE(ray_hit(Ray{{0.25f, 2, 0.0f}, {0, 0, 1}}, b, box));
  EXPECT_NEAR(*ray_hit(Ray{{0.0f, 2, 0}, {0, -1, 0}}, b, box), 2 - 0.3f, 1e-5f);
  // The same body in a box turned back by -90 degrees lies along x again in the world.
  const Eigen::Quaternionf back(
      Eigen::AngleAxisf(-std::numbers::pi_v<float> / 2, Eigen::Vector3f::UnitZ()));
  EXPECT_NEAR(*ray_hit(Ray{{-2, 0.0f, 0}, {1, 0, 0}}, b, back), 2 - 0.3f, 1e-5f);
  EXPECT_FALSE(ray_hit(Ray{{-2, 0.25f, 0}, {1, 0, 0}}, b, back));

  // A capsule along y: its side, its caps, nothing beyond them.
  BodyModel c;
  c.shape = "capsule";
  c.kind = "dynamic";
  c.radius = 0.1f;
  c.half_length = 0.2f;
  EXPECT_NEAR(*ray_hit(Ray{{-2, 0.15f, 0}, {1, 0, 0}}, c, box), 2 - 0.1f, 1e-5f);
  EXPECT_NEAR(*ray_hit(Ray{{-2, 0.25f, 0}, {1, 0, 0}}, c, box), 2 - std::sqrt(0.01f - 0.0025f),
              1e-5f);
  EXPECT_NEAR(*ray_hit(Ray{{0, 2, 0}, {0, -1, 0}}, c, box), 2 - 0.3f, 1e-5f);
  EXPECT_FALSE(ray_hit(Ray{{-2, 0.31f, 0}, {1, 0, 0}}, c, box));

  // A mesh: the unit cube's twelve triangles, scaled to half a metre, hit where the box shape is.
  BodyModel m;
  m.shape = "mesh";
  m.kind = "kinematic";
  m.scale = 0.25f;
  for (int k = 0; k < 8; ++k)
    m.vertices.push_back({k & 1 ? 1.f : -1.f, k & 2 ? 1.f : -1.f, k & 4 ? 1.f : -1.f});
  m.triangles = {{0, 2, 1}, {1, 2, 3}, {4, 5, 6}, {5, 7, 6}, {0, 1, 4}, {1, 5, 4},
                 {2, 6, 3}, {3, 6, 7}, {0, 4, 2}, {2, 4, 6}, {1, 3, 5}, {3, 7, 5}};
  BodyModel cube = b;
  cube.orientation = Eigen::Quaternionf::Identity();
  cube.half_extents = {0.25f, 0.25f, 0.25f};
  for (const Ray& r : {Ray{{-2, 0.1f, 0.05f}, {1, 0, 0}},
                       Ray{{0.1f, 0.1f, 3}, Eigen::Vector3f(-0.1f, 0.05f, -1).normalized()}}) {
    ASSERT_TRUE(ray_hit(r, m, box));
    EXPECT_NEAR(*ray_hit(r, m, box), *ray_hit(r, cube, box), 1e-5f);
  }
  EXPECT_FALSE(ray_hit(Ray{{-2, 0.26f, 0}, {1, 0, 0}}, m, box));
}

TEST(BodyPicking, PicksTheNearestMovableBodyUnderTheCursor) {
  const View v;
  const Eigen::Quaternionf box = Eigen::Quaternionf::Identity();
  // A static sphere in front of a kinematic one, both on the line of sight through the origin.
  const Eigen::Vector3f towards_eye = (v.camera.eye() - Eigen::Vector3f::Zero()).normalized();
  std::vector<BodyModel> bodies{sphere(7, 0.4f * towards_eye, 0.05f, "static"),
                                sphere(9, Eigen::Vector3f::Zero(), 0.1f)};
  const Ray r = v.through(Eigen::Vector3f::Zero());
  const auto movable = pick_body(r, bodies, box);
  ASSERT_TRUE(movable);
  EXPECT_EQ(movable->id, 9u);
  EXPECT_NEAR((movable->point - Eigen::Vector3f::Zero()).norm(), 0.1f, 1e-4f) << "on its surface";
  const auto any = pick_body(r, bodies, box, /*any=*/true);
  ASSERT_TRUE(any);
  EXPECT_EQ(any->id, 7u);
  // Beside both: nothing.
  EXPECT_FALSE(pick_body(v.through({0.3f, 0.3f, 0}), bodies, box, true));
}

TEST(BodyDragging, TheBodyFollowsTheCursorWithTheDragsVelocityAndStaysInTheBox) {
  const View v;
  // A turned box: the drag works in its frame.
  const Eigen::Quaternionf box(Eigen::AngleAxisf(0.3f, Eigen::Vector3f::UnitZ()));
  BodyModel ball = sphere(3, {0.1f, 0.0f, 0.0f}, 0.05f);
  std::vector<BodyModel> bodies{ball};
  const Eigen::Vector3f centre = box * ball.position;
  const auto pick = pick_body(v.through(centre), bodies, box);
  ASSERT_TRUE(pick);
  BodyDrag drag(*pick, ball, v.camera.forward(), box, {1, 1, 1});
  EXPECT_EQ(drag.id(), 3u);

  // The cursor moves to where a point 0.2 m to the camera's right of the picked point projects.
  const Eigen::Vector3f shift = 0.2f * v.camera.right();
  const auto target = drag.update(v.through(pick->point + shift), 0.5f);
  ASSERT_TRUE(target);
  const Eigen::Vector3f moved = box.conjugate() * shift;  // in the box frame
  EXPECT_LT((target->position - (ball.position + moved)).norm(), 1e-3f);
  EXPECT_LT((target->velocity - moved / 0.5f).norm(), 2e-3f);
  // Standing still: no velocity.
  const auto still = drag.update(v.through(pick->point + shift), 0.1f);
  ASSERT_TRUE(still);
  EXPECT_LT(still->velocity.norm(), 1e-3f);

  // Far beyond the wall: held inside, its bounding sphere within the box.
  const auto far = drag.update(v.through(pick->point + 5.0f * v.camera.right()), 0.1f);
  ASSERT_TRUE(far);
  for (int k = 0; k < 3; ++k) EXPECT_LE(std::abs(far->position[k]), 0.5f - 0.05f + 1e-6f);
  // A ray parallel to the drag plane goes nowhere.
  EXPECT_FALSE(drag.update(Ray{v.camera.eye(), v.camera.right()}, 0.1f));
}

TEST(BodyState, ShapesAndPosesAreReadAndBadMeshesDropped) {
  v1::State state;
  v1::BodyShape* ball = state.add_bodies();
  ball->set_id(4);
  ball->set_shape("sphere");
  ball->set_kind("kinematic");
  ball->set_radius(0.1f);
  ball->set_scale(1.5f);
  for (float x : {0.1f, 0.2f, 0.3f}) ball->mutable_pose()->add_position(x);
  v1::BodyShape* mesh = state.add_bodies();
  mesh->set_id(5);
  mesh->set_shape("mesh");
  mesh->set_kind("static");
  const float vertices[9] = {0, 0, 0, 1, 0, 0, 0, 1, 0};
  const std::uint32_t bad[3] = {0, 1, 3};  // names a fourth vertex of three
  mesh->set_vertex_count(3);
  mesh->set_triangle_count(1);
  mesh->set_vertices(std::string(reinterpret_cast<const char*>(vertices), sizeof vertices));
  mesh->set_indices(std::string(reinterpret_cast<const char*>(bad), sizeof bad));
  auto bodies = bodies_from_state(state);
  ASSERT_EQ(bodies.size(), 2u);
  EXPECT_EQ(bodies[0].id, 4u);
  EXPECT_TRUE(bodies[0].movable());
  EXPECT_FLOAT_EQ(bodies[0].bounding_radius(), 0.15f);
  EXPECT_FLOAT_EQ(bodies[0].position.y(), 0.2f);
  EXPECT_FALSE(bodies[1].movable());
  EXPECT_TRUE(bodies[1].triangles.empty()) << "an index naming no vertex drops the mesh";
  EXPECT_TRUE(body_triangles(bodies[1]).positions.empty());
  const std::uint32_t good[3] = {0, 1, 2};
  mesh->set_indices(std::string(reinterpret_cast<const char*>(good), sizeof good));
  bodies = bodies_from_state(state);
  EXPECT_EQ(bodies[1].triangles.size(), 1u);
  EXPECT_EQ(body_triangles(bodies[1]).positions.size(), 3u);

  // A frame's poses move the bodies it names.
  v1::ParticleFrame frame;
  v1::BodyPose* pose = frame.add_bodies();
  pose->set_id(4);
  for (float x : {-0.1f, 0.0f, 0.25f}) pose->add_position(x);
  for (float q : {0.0f, 1.0f, 0.0f, 0.0f}) pose->add_orientation(q);
  apply_poses(frame.bodies(), bodies);
  EXPECT_FLOAT_EQ(bodies[0].position.z(), 0.25f);
  EXPECT_NEAR(std::abs(bodies[0].orientation.x()), 1.0f, 1e-6f);
  EXPECT_FLOAT_EQ(bodies[1].position.x(), 0.0f);
}

TEST(BodyState, EveryShapesSurfaceEnclosesItsVolume) {
  // Each triangle soup's outward normals and positions: the divergence theorem gives the volume
  // (1/3 sum of (p . n) dA) of the shape it closes.
  const auto volume = [](const TriangleSoup& s) {
    double v = 0;
    for (std::size_t i = 0; i + 2 < s.positions.size(); i += 3) {
      const Eigen::Vector3d a = s.positions[i].cast<double>(),
                            b = s.positions[i + 1].cast<double>(),
                            c = s.positions[i + 2].cast<double>();
      v += a.dot(b.cross(c)) / 6.0;
    }
    return std::abs(v);
  };
  BodyModel b;
  b.shape = "box";
  b.half_extents = {0.1f, 0.2f, 0.3f};
  b.scale = 2;
  EXPECT_NEAR(volume(body_triangles(b)), 8 * 0.2 * 0.4 * 0.6, 1e-6);
  BodyModel s = sphere(1, {0, 0, 0}, 0.1f);
  EXPECT_NEAR(volume(body_triangles(s, 64)), 4.0 / 3 * std::numbers::pi * 1e-3, 0.01 * 4.2e-3);
  BodyModel c = s;
  c.shape = "capsule";
  c.half_length = 0.2f;
  const double capsule = 4.0 / 3 * std::numbers::pi * 1e-3 + std::numbers::pi * 0.01 * 0.4;
  EXPECT_NEAR(volume(body_triangles(c, 64)), capsule, 0.01 * capsule);
}

}  // namespace
}  // namespace sph::viewer
