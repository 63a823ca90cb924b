// Camera maths: the projection the tests use to find things on screen must be the one drawn.
#include "camera.h"

#include <gtest/gtest.h>

#include <cmath>

#include "frame_geometry.h"

namespace sph::viewer {
namespace {

constexpr float kTol = 1e-4f;

TEST(Camera, DefaultEyeIsOnPlusZRaisedByThePitch) {
  CameraPose pose;
  pose.pitch_deg = 30;
  pose.distance = 2;
  Camera c({}, pose);
  EXPECT_NEAR(c.eye().x(), 0, kTol);
  EXPECT_NEAR(c.eye().y(), 2 * std::sin(30 * M_PI / 180), kTol);
  EXPECT_NEAR(c.eye().z(), 2 * std::cos(30 * M_PI / 180), kTol);
}

TEST(Camera, ViewPutsTheEyeAtTheOriginLookingDownMinusZ) {
  CameraPose pose;
  pose.target = {0.1f, -0.2f, 0.3f};
  pose.yaw_deg = 40;
  pose.pitch_deg = -20;
  pose.distance = 3;
  Camera c({}, pose);
  const Eigen::Matrix4f v = c.view();
  EXPECT_NEAR((v * c.eye().homogeneous()).head<3>().norm(), 0, kTol);
  const Eigen::Vector3f t = (v * pose.target.homogeneous()).head<3>();
  EXPECT_NEAR(t.x(), 0, kTol);
  EXPECT_NEAR(t.y(), 0, kTol);
  EXPECT_NEAR(t.z(), -3, kTol);
  // A rotation: the upper 3x3 block is orthonormal.
  const Eigen::Matrix3f r = v.block<3, 3>(0, 0);
  EXPECT_TRUE((r * r.transpose()).isIdentity(1e-5f));
}

TEST(Camera, TargetProjectsToTheCentreAndUpIsUp) {
  Camera c;
  const Eigen::Matrix4f vp = c.projection(1280.0f / 800.0f) * c.view();
  const ScreenPoint centre = project_to_pixels(c.pose().target, vp, 1280, 800);
  EXPECT_NEAR(centre.pixel.x(), 640, 1e-2);
  EXPECT_NEAR(centre.pixel.y(), 400, 1e-2);
  EXPECT_NEAR(centre.clip_w, c.pose().distance, 1e-4);
  // A point above the target lands higher on screen (smaller row).
  const ScreenPoint above =
      project_to_pixels(c.pose().target + Eigen::Vector3f(0, 0.1f, 0), vp, 1280, 800);
  EXPECT_LT(above.pixel.y(), centre.pixel.y());
  const ScreenPoint right =
      project_to_pixels(c.pose().target + Eigen::Vector3f(0.1f, 0, 0), vp, 1280, 800);
  EXPECT_GT(right.pixel.x(), centre.pixel.x());
}

TEST(Camera, SphereDiameterMatchesTheProjectedRadius) {
  Camera c;
  const float aspect = 1.5f;
  const Eigen::Matrix4f p = c.projection(aspect);
  const Eigen::Matrix4f vp = p * c.view();
  const float r = 0.05f;
  const ScreenPoint centre = project_to_pixels(c.pose().target, vp, 900, 600);
  const ScreenPoint edge = project_to_pixels(c.pose().target + r * c.right(), vp, 900, 600);
  const float d = sphere_diameter_px(r, p, centre.clip_w, 600);
  EXPECT_NEAR(d, 2 * (edge.pixel - centre.pixel).norm(), 1e-2);
  EXPECT_FLOAT_EQ(sphere_diameter_px(r, p, -1, 600), 0);
}

TEST(Camera, KeysMoveEyeAndTargetTogether) {
  Camera c;
  const Eigen::Vector3f eye0 = c.eye();
  c.move({1, 0, 0}, 0.5f);  // right arrow for half a second at 1 m/s
  EXPECT_NEAR(c.eye().x() - eye0.x(), 0.5f, kTol);
  EXPECT_NEAR(c.eye().y(), eye0.y(), kTol);
  c.move({0, -1, 0}, 0.25f);  // q
  EXPECT_NEAR(c.eye().y() - eye0.y(), -0.25f, kTol);
  // Forward stays horizontal whatever the pitch.
  const float y = c.eye().y();
  c.move({0, 0, 1}, 1.0f);
  EXPECT_NEAR(c.eye().y(), y, kTol);
  EXPECT_NEAR(c.eye().z() - eye0.z(), -1.0f, kTol);
}

TEST(Camera, OrbitKeepsDistanceAndClampsPitch) {
  Camera c;
  const float d0 = (c.eye() - c.pose().target).norm();
  c.orbit(200, 0);
  EXPECT_NEAR((c.eye() - c.pose().target).norm(), d0, kTol);
  EXPECT_NEAR(c.pose().yaw_deg, -60, 1e-3);
  c.orbit(0, 10000);
  EXPECT_LT(c.pose().pitch_deg, 89.01f);
  EXPECT_TRUE(c.view().allFinite());
}

TEST(Camera, ZoomApproachesAndStaysInBounds) {
  Camera c;
  const float d0 = c.pose().distance;
  c.zoom(1);
  EXPECT_NEAR(c.pose().distance, d0 * 0.9f, kTol);
  c.zoom(1000);
  EXPECT_FLOAT_EQ(c.pose().distance, c.settings().min_distance);
  c.zoom(-1000);
  EXPECT_FLOAT_EQ(c.pose().distance, c.settings().max_distance);
}

TEST(FrameGeometry, OrientationIsNormalisedAndMalformedIsIdentity) {
  google::protobuf::RepeatedField<float> q;
  EXPECT_TRUE(orientation_from_wire(q).isApprox(Eigen::Quaternionf::Identity()));
  for (float v : {2.0f, 0.0f, 0.0f, 2.0f}) q.Add(v);  // 90 degrees about z, not unit
  const Eigen::Quaternionf r = orientation_from_wire(q);
  EXPECT_NEAR(r.norm(), 1, 1e-6);
  EXPECT_TRUE((r * Eigen::Vector3f::UnitX()).isApprox(Eigen::Vector3f::UnitY(), 1e-5f));
  q.Set(0, NAN);
  EXPECT_TRUE(orientation_from_wire(q).isApprox(Eigen::Quaternionf::Identity()));
}

TEST(FrameGeometry, BoxSizeFallsBackToTheUnitCube) {
  google::protobuf::RepeatedField<float> s;
  EXPECT_TRUE(box_size_from_wire(s).isApprox(Eigen::Vector3f::Ones()));
  for (float v : {2.0f, 1.0f, 0.5f}) s.Add(v);
  EXPECT_TRUE(box_size_from_wire(s).isApprox(Eigen::Vector3f(2, 1, 0.5f)));
  s.Set(1, -1.0f);
  EXPECT_TRUE(box_size_from_wire(s).isApprox(Eigen::Vector3f::Ones()));
}

}  // namespace
}  // namespace sph::viewer
