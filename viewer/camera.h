// The viewer's camera: an orbit camera around a target point (the cube's centre at start), with
// the original program's key moves (arrows and q/e translate it) and today's mouse orbit and wheel zoom.
// Pure maths on Eigen types, no window, so tests can compute where things land on screen.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace sph::viewer {

struct CameraSettings {
  float fov_y_deg = 45.0f;        // vertical field of view
  float near_plane = 0.01f;       // m
  float far_plane = 100.0f;       // m
  float move_speed = 1.0f;        // m/s for the arrow and q/e keys
  float orbit_deg_per_px = 0.3f;  // mouse drag
  float zoom_per_step = 0.9f;     // distance factor per wheel step (inwards)
  float min_distance = 0.05f;     // m
  float max_distance = 50.0f;     // m
};

// Where the camera looks from: yaw turns about world +y, pitch tilts up (positive looks down at
// the target from above). yaw = pitch = 0 puts the eye on +z looking towards -z, the default
// rotation axis of the box, so the cube turns in the picture plane.
struct CameraPose {
  Eigen::Vector3f target{0, 0, 0};  // m, world frame
  float yaw_deg = 0;
  float pitch_deg = 20;
  float distance = 2.6f;  // m
};

class Camera {
 public:
  explicit Camera(CameraSettings settings = {}, CameraPose pose = {});

  const CameraPose& pose() const { return pose_; }
  const CameraSettings& settings() const { return settings_; }
  void set_pose(const CameraPose& pose);

  Eigen::Vector3f eye() const;
  // Unit vectors of the camera frame in world coordinates.
  Eigen::Vector3f forward() const;
  Eigen::Vector3f right() const;
  Eigen::Vector3f up() const;

  // Right-handed look-at view matrix (world -> eye) and an OpenGL perspective projection
  // (eye -> clip, depth mapped to [-1, 1]).
  Eigen::Matrix4f view() const;
  Eigen::Matrix4f projection(float aspect) const;

  // Translate eye and target together; `direction` is in the camera frame
  // (x right, y world up, z forward), scaled by move_speed * seconds.
  void move(const Eigen::Vector3f& direction, float seconds);
  // Mouse drag in pixels: turn about the target. Pitch stays inside (-89, 89) degrees so the
  // view never flips over the pole.
  void orbit(float dx_px, float dy_px);
  // Wheel steps, positive towards the target.
  void zoom(float steps);

 private:
  CameraSettings settings_;
  CameraPose pose_;
};

// Pixel position (origin top left, y down, pixel centres at +0.5) of a world point, and its
// clip-space w (its distance along the view axis); w <= 0 means behind the camera.
struct ScreenPoint {
  Eigen::Vector2f pixel;
  float clip_w;
};
ScreenPoint project_to_pixels(const Eigen::Vector3f& world, const Eigen::Matrix4f& view_projection,
                              int width, int height);

// Diameter in pixels of a sphere of `radius` at clip-space depth `clip_w`: the point size the
// particle shader uses, radius * P11 * height / w (P11 = 1/tan(fov/2), so the sphere covers
// 2 r P11 / w of the 2-unit-high NDC range). Kept here so the shader and the tests agree.
float sphere_diameter_px(float radius, const Eigen::Matrix4f& projection, float clip_w, int height);

}  // namespace sph::viewer
