#include "camera.h"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace sph::viewer {
namespace {

float radians(float degrees) {
  return degrees * std::numbers::pi_v<float> / 180.0f;
}

constexpr float kMaxPitchDeg = 89.0f;

}  // namespace

Camera::Camera(CameraSettings settings, CameraPose pose) : settings_(settings) {
  set_pose(pose);
}

void Camera::set_pose(const CameraPose& pose) {
  pose_ = pose;
  pose_.pitch_deg = std::clamp(pose_.pitch_deg, -kMaxPitchDeg, kMaxPitchDeg);
  pose_.distance = std::clamp(pose_.distance, settings_.min_distance, settings_.max_distance);
}

Eigen::Vector3f Camera::forward() const {
  // Direction from the eye to the target. With yaw = pitch = 0 it is -z.
  const float yaw = radians(pose_.yaw_deg);
  const float pitch = radians(pose_.pitch_deg);
  return Eigen::Vector3f(-std::sin(yaw) * std::cos(pitch), -std::sin(pitch),
                         -std::cos(yaw) * std::cos(pitch));
}

Eigen::Vector3f Camera::right() const {
  return forward().cross(Eigen::Vector3f::UnitY()).normalized();
}

Eigen::Vector3f Camera::up() const {
  return right().cross(forward());
}

Eigen::Vector3f Camera::eye() const {
  return pose_.target - pose_.distance * forward();
}

Eigen::Matrix4f Camera::view() const {
  const Eigen::Vector3f f = forward();
  const Eigen::Vector3f r = right();
  const Eigen::Vector3f u = up();
  const Eigen::Vector3f e = eye();
  Eigen::Matrix4f m = Eigen::Matrix4f::Identity();
  m.block<1, 3>(0, 0) = r.transpose();
  m.block<1, 3>(1, 0) = u.transpose();
  m.block<1, 3>(2, 0) = -f.transpose();
  m(0, 3) = -r.dot(e);
  m(1, 3) = -u.dot(e);
  m(2, 3) = f.dot(e);
  return m;
}

Eigen::Matrix4f Camera::projection(float aspect) const {
  // The classic gluPerspective matrix.
  const float f = 1.0f / std::tan(radians(settings_.fov_y_deg) / 2.0f);
  const float n = settings_.near_plane;
  const float fa = settings_.far_plane;
  Eigen::Matrix4f p = Eigen::Matrix4f::Zero();
  p(0, 0) = f / std::max(aspect, 1e-6f);
  p(1, 1) = f;
  p(2, 2) = (fa + n) / (n - fa);
  p(2, 3) = 2.0f * fa * n / (n - fa);
  p(3, 2) = -1.0f;
  return p;
}

void Camera::move(const Eigen::Vector3f& direction, float seconds) {
  // Forward moves stay horizontal so that "forward" never drifts up or down with the pitch.
  Eigen::Vector3f flat_forward = forward();
  flat_forward.y() = 0;
  if (flat_forward.squaredNorm() > 1e-12f) flat_forward.normalize();
  const Eigen::Vector3f delta = direction.x() * right() + direction.y() * Eigen::Vector3f::UnitY() +
                                direction.z() * flat_forward;
  pose_.target += settings_.move_speed * seconds * delta;
}

void Camera::orbit(float dx_px, float dy_px) {
  // Dragging right turns the scene to the right: the eye moves left around the target.
  pose_.yaw_deg = std::remainder(pose_.yaw_deg - dx_px * settings_.orbit_deg_per_px, 360.0f);
  pose_.pitch_deg =
      std::clamp(pose_.pitch_deg + dy_px * settings_.orbit_deg_per_px, -kMaxPitchDeg, kMaxPitchDeg);
}

void Camera::zoom(float steps) {
  pose_.distance = std::clamp(pose_.distance * std::pow(settings_.zoom_per_step, steps),
                              settings_.min_distance, settings_.max_distance);
}

ScreenPoint project_to_pixels(const Eigen::Vector3f& world, const Eigen::Matrix4f& view_projection,
                              int width, int height) {
  const Eigen::Vector4f clip = view_projection * world.homogeneous();
  const float w = clip.w();
  const float inv = std::abs(w) > 1e-12f ? 1.0f / w : 0.0f;
  const float ndc_x = clip.x() * inv;
  const float ndc_y = clip.y() * inv;
  // NDC y points up, pixel rows go down.
  return {Eigen::Vector2f((ndc_x + 1.0f) * 0.5f * width, (1.0f - ndc_y) * 0.5f * height), w};
}

float sphere_diameter_px(float radius, const Eigen::Matrix4f& projection, float clip_w,
                         int height) {
  if (clip_w <= 0) return 0;
  return radius * projection(1, 1) * static_cast<float>(height) / clip_w;
}

}  // namespace sph::viewer
