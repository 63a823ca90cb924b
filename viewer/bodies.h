// The solid bodies as the viewer sees them (proto/sph.proto: BodyShape in the State, BodyPose in
// every frame): their surfaces as triangles for drawing, the pick ray from a pixel and its first
// hit on a body, and the drag that moves a picked body through the water. Pure maths on Eigen
// types, no window: tests/viewer/bodies_test.cpp checks it headless.
//
// Frames: a body point x (its own frame, unscaled) is at position + orientation (scale x) in the
// box frame, and the box orientation of the frame turns that into the world frame the camera sees.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "sph.pb.h"

namespace sph::viewer {

struct BodyModel {
  std::uint32_t id = 0;
  std::string shape;  // "box", "sphere", "capsule" or "mesh"
  std::string kind;   // "static", "kinematic" or "dynamic"
  float scale = 1;
  Eigen::Vector3f half_extents{0, 0, 0};  // box, before scale
  float radius = 0, half_length = 0;      // sphere, capsule, before scale
  std::vector<Eigen::Vector3f> vertices;  // mesh, body frame, before scale
  std::vector<std::array<std::uint32_t, 3>> triangles;
  // Pose, box frame.
  Eigen::Vector3f position{0, 0, 0};
  Eigen::Quaternionf orientation = Eigen::Quaternionf::Identity();
  Eigen::Vector3f velocity{0, 0, 0};

  // Kinematic and dynamic bodies may be dragged; static ones stand where they are.
  bool movable() const { return kind == "kinematic" || kind == "dynamic"; }
  // The radius of a sphere about the body's origin that holds it, m (scaled).
  float bounding_radius() const;
};

// The State's bodies with the poses it lists. A mesh whose arrays do not match its counts, or
// whose indices name no vertex, comes without triangles (drawn as nothing, picked never).
std::vector<BodyModel> bodies_from_state(const sph::v1::State& state);
// A frame's poses onto the bodies of the same id; bodies the frame does not list keep theirs.
void apply_poses(const google::protobuf::RepeatedPtrField<sph::v1::BodyPose>& poses,
                 std::vector<BodyModel>& bodies);

// World from body frame (scale included) for a box turned by `box` (world from box frame).
Eigen::Affine3f body_to_world(const BodyModel& body, const Eigen::Quaternionf& box);

// The body's surface as separate triangles, three vertices each, with outward normals, in its
// own frame and scaled: `segments` around a sphere's or a capsule's axis.
struct TriangleSoup {
  std::vector<Eigen::Vector3f> positions;
  std::vector<Eigen::Vector3f> normals;
};
TriangleSoup body_triangles(const BodyModel& body, int segments = 24);

struct Ray {
  Eigen::Vector3f origin{0, 0, 0};
  Eigen::Vector3f direction{0, 0, -1};  // unit
};
// The ray from the eye through a pixel (origin top left, y down, as camera.h project_to_pixels),
// world frame: the inverse of the view-projection at the near and far planes.
Ray pick_ray(const Eigen::Matrix4f& view, const Eigen::Matrix4f& projection,
             const Eigen::Vector2f& pixel, int width, int height);

// Distance along the ray to its first entry into the body's surface (t >= 0), or none.
std::optional<float> ray_hit(const Ray& ray, const BodyModel& body, const Eigen::Quaternionf& box);

struct Pick {
  std::uint32_t id = 0;
  float distance = 0;              // along the ray, m
  Eigen::Vector3f point{0, 0, 0};  // world frame
};
// The nearest body the ray hits (movable ones only, unless `any`).
std::optional<Pick> pick_body(const Ray& ray, const std::vector<BodyModel>& bodies,
                              const Eigen::Quaternionf& box, bool any = false);

// A picked body follows the point where the mouse's ray meets the plane through the picked point
// that faces the camera, so it stays under the cursor; its new position is kept inside the box
// (its bounding sphere within the walls) and its velocity is the drag's, over the last update.
class BodyDrag {
 public:
  BodyDrag(const Pick& pick, const BodyModel& body, const Eigen::Vector3f& camera_forward,
           const Eigen::Quaternionf& box, const Eigen::Vector3f& box_size);

  struct Target {
    Eigen::Vector3f position;  // box frame, m
    Eigen::Vector3f velocity;  // box frame, m/s
  };
  // Where the body goes for the ray `seconds` after the last update (or the pick); none when the
  // ray runs parallel to the plane or meets it behind the eye.
  std::optional<Target> update(const Ray& ray, float seconds);
  std::uint32_t id() const { return id_; }

 private:
  std::uint32_t id_;
  Eigen::Vector3f plane_point_, plane_normal_;  // world frame
  Eigen::Vector3f offset_;                      // body origin minus picked point, box frame
  Eigen::Vector3f last_position_;               // box frame
  Eigen::Quaternionf box_;
  Eigen::Vector3f limit_;  // |position| per axis, box frame
};

}  // namespace sph::viewer
