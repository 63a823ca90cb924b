#include "bodies.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <numbers>

#include "frame_geometry.h"

namespace sph::viewer {
namespace {

Eigen::Vector3f vec3(const google::protobuf::RepeatedField<float>& v,
                     const Eigen::Vector3f& fallback) {
  if (v.size() != 3) return fallback;
  const Eigen::Vector3f out(v[0], v[1], v[2]);
  return out.allFinite() ? out : fallback;
}

void read_pose(const sph::v1::BodyPose& pose, BodyModel& b) {
  b.position = vec3(pose.position(), b.position);
  if (pose.orientation_size() == 4) b.orientation = orientation_from_wire(pose.orientation());
  b.velocity = vec3(pose.velocity(), b.velocity);
}

void read_mesh(const sph::v1::BodyShape& s, BodyModel& b) {
  const std::size_t nv = s.vertex_count(), nt = s.triangle_count();
  if (s.vertices().size() != nv * 3 * sizeof(float) ||
      s.indices().size() != nt * 3 * sizeof(std::uint32_t))
    return;
  std::vector<Eigen::Vector3f> vertices(nv);
  std::vector<std::array<std::uint32_t, 3>> triangles(nt);
  // Vector3f and std::array<uint32_t, 3> are packed: the wire layout.
  std::memcpy(static_cast<void*>(vertices.data()), s.vertices().data(), s.vertices().size());
  std::memcpy(triangles.data(), s.indices().data(), s.indices().size());
  for (const auto& t : triangles)
    for (std::uint32_t i : t)
      if (i >= nv) return;
  for (const auto& v : vertices)
    if (!v.allFinite()) return;
  b.vertices = std::move(vertices);
  b.triangles = std::move(triangles);
}

// The ray in the body's own unscaled frame; its parameter t is the world one (the map is affine
// and the direction is not renormalised).
Ray to_body(const Ray& ray, const BodyModel& body, const Eigen::Quaternionf& box) {
  const Eigen::Affine3f inverse = body_to_world(body, box).inverse();
  return {inverse * ray.origin, inverse.linear() * ray.direction};
}

// Smallest t >= 0 with |o + t d - c| = r.
std::optional<float> hit_sphere(const Ray& r, const Eigen::Vector3f& centre, float radius) {
  const Eigen::Vector3f o = r.origin - centre;
  const float a = r.direction.squaredNorm(), b = o.dot(r.direction),
              c = o.squaredNorm() - radius * radius;
  const float disc = b * b - a * c;
  if (a <= 0 || disc < 0) return std::nullopt;
  const float root = std::sqrt(disc);
  const float t0 = (-b - root) / a, t1 = (-b + root) / a;
  if (t0 >= 0) return t0;
  if (t1 >= 0) return t1;
  return std::nullopt;
}

// Slabs (Kay & Kajiya 1986): the latest entry and the earliest exit over the three axes.
std::optional<float> hit_box(const Ray& r, const Eigen::Vector3f& half) {
  float enter = -std::numeric_limits<float>::infinity(),
        leave = std::numeric_limits<float>::infinity();
  for (int k = 0; k < 3; ++k) {
    const float o = r.origin[k], d = r.direction[k];
    if (std::abs(d) < 1e-12f) {
      if (o < -half[k] || o > half[k]) return std::nullopt;
      continue;
    }
    float t0 = (-half[k] - o) / d, t1 = (half[k] - o) / d;
    if (t0 > t1) std::swap(t0, t1);
    enter = std::max(enter, t0);
    leave = std::min(leave, t1);
  }
  if (enter > leave || leave < 0) return std::nullopt;
  return std::max(enter, 0.0f);
}

// The side of a cylinder of radius r about y, for |y| <= half_length.
std::optional<float> hit_cylinder_side(const Ray& r, float radius, float half_length) {
  const Eigen::Vector2f o(r.origin.x(), r.origin.z()), d(r.direction.x(), r.direction.z());
  const float a = d.squaredNorm(), b = o.dot(d), c = o.squaredNorm() - radius * radius;
  const float disc = b * b - a * c;
  if (a < 1e-12f || disc < 0) return std::nullopt;
  const float root = std::sqrt(disc);
  for (float t : {(-b - root) / a, (-b + root) / a}) {
    if (t < 0) continue;
    if (std::abs(r.origin.y() + t * r.direction.y()) <= half_length) return t;
  }
  return std::nullopt;
}

// Moeller & Trumbore 1997, "Fast, Minimum Storage Ray/Triangle Intersection".
std::optional<float> hit_triangle(const Ray& r, const Eigen::Vector3f& a, const Eigen::Vector3f& b,
                                  const Eigen::Vector3f& c) {
  const Eigen::Vector3f e1 = b - a, e2 = c - a;
  const Eigen::Vector3f p = r.direction.cross(e2);
  const float det = e1.dot(p);
  if (std::abs(det) < 1e-12f) return std::nullopt;
  const float inv = 1.0f / det;
  const Eigen::Vector3f s = r.origin - a;
  const float u = s.dot(p) * inv;
  if (u < 0 || u > 1) return std::nullopt;
  const Eigen::Vector3f q = s.cross(e1);
  const float v = r.direction.dot(q) * inv;
  if (v < 0 || u + v > 1) return std::nullopt;
  const float t = e2.dot(q) * inv;
  if (t < 0) return std::nullopt;
  return t;
}

std::optional<float> nearer(std::optional<float> a, std::optional<float> b) {
  if (!a) return b;
  if (!b) return a;
  return std::min(*a, *b);
}

// A surface of revolution about y: the profile's points (distance from the axis, height) with
// their normals (in the same plane), turned in `segments` steps.
void revolve(const std::vector<Eigen::Vector2f>& profile,
             const std::vector<Eigen::Vector2f>& normal, int segments, TriangleSoup& out) {
  const auto at = [&](std::size_t i, int s, Eigen::Vector3f& p, Eigen::Vector3f& n) {
    const float phi = 2.0f * std::numbers::pi_v<float> * float(s) / float(segments);
    const float c = std::cos(phi), si = std::sin(phi);
    p = {profile[i].x() * c, profile[i].y(), profile[i].x() * si};
    n = Eigen::Vector3f(normal[i].x() * c, normal[i].y(), normal[i].x() * si).normalized();
  };
  for (std::size_t i = 0; i + 1 < profile.size(); ++i)
    for (int s = 0; s < segments; ++s) {
      Eigen::Vector3f p[4], n[4];
      at(i, s, p[0], n[0]);
      at(i, s + 1, p[1], n[1]);
      at(i + 1, s, p[2], n[2]);
      at(i + 1, s + 1, p[3], n[3]);
      for (int k : {0, 2, 1, 1, 2, 3}) {
        out.positions.push_back(p[k]);
        out.normals.push_back(n[k]);
      }
    }
}

// A hemisphere's profile from the pole (sign -1 below, +1 above) to the equator, or the reverse.
void arc(float radius, float y0, int sign, int steps, bool from_pole,
         std::vector<Eigen::Vector2f>& profile, std::vector<Eigen::Vector2f>& normal) {
  for (int k = 0; k <= steps; ++k) {
    const int j = from_pole ? k : steps - k;
    const float theta = 0.5f * std::numbers::pi_v<float> * float(steps - j) / float(steps);
    const Eigen::Vector2f n(std::cos(theta), sign * std::sin(theta));
    profile.push_back(Eigen::Vector2f(0, y0) + radius * n);
    normal.push_back(n);
  }
}

}  // namespace

float BodyModel::bounding_radius() const {
  if (shape == "box") return scale * half_extents.norm();
  if (shape == "sphere") return scale * radius;
  if (shape == "capsule") return scale * (radius + half_length);
  float r = 0;
  for (const auto& v : vertices) r = std::max(r, v.norm());
  return scale * r;
}

std::vector<BodyModel> bodies_from_state(const sph::v1::State& state) {
  std::vector<BodyModel> out;
  for (const auto& s : state.bodies()) {
    BodyModel b;
    b.id = s.id();
    b.shape = s.shape();
    b.kind = s.kind();
    b.scale = std::isfinite(s.scale()) && s.scale() > 0 ? s.scale() : 1.0f;
    b.half_extents = vec3(s.half_extents(), Eigen::Vector3f::Zero());
    b.radius = std::isfinite(s.radius()) ? s.radius() : 0.0f;
    b.half_length = std::isfinite(s.half_length()) ? s.half_length() : 0.0f;
    if (b.shape == "mesh") read_mesh(s, b);
    read_pose(s.pose(), b);
    out.push_back(std::move(b));
  }
  return out;
}

void apply_poses(const google::protobuf::RepeatedPtrField<sph::v1::BodyPose>& poses,
                 std::vector<BodyModel>& bodies) {
  for (const auto& pose : poses)
    for (auto& b : bodies)
      if (b.id == pose.id()) read_pose(pose, b);
}

Eigen::Affine3f body_to_world(const BodyModel& body, const Eigen::Quaternionf& box) {
  Eigen::Affine3f m = Eigen::Affine3f::Identity();
  m.rotate(box);
  m.translate(body.position);
  m.rotate(body.orientation);
  m.scale(body.scale);
  return m;
}

TriangleSoup body_triangles(const BodyModel& b, int segments) {
  TriangleSoup out;
  segments = std::max(segments, 3);
  if (b.shape == "box") {
    const Eigen::Vector3f h = b.scale * b.half_extents;
    for (int axis = 0; axis < 3; ++axis)
      for (int sign : {-1, 1}) {
        const int u = (axis + 1) % 3, v = (axis + 2) % 3;
        Eigen::Vector3f n = Eigen::Vector3f::Zero();
        n[axis] = float(sign);
        Eigen::Vector3f corner[4];
        for (int k = 0; k < 4; ++k) {
          corner[k][axis] = sign * h[axis];
          corner[k][u] = (k & 1 ? 1 : -1) * h[u];
          corner[k][v] = (k & 2 ? 1 : -1) * h[v];
        }
        // Counter-clockwise seen from outside: u x v points along +axis.
        const std::array<int, 6> order =
            sign > 0 ? std::array<int, 6>{0, 1, 2, 1, 3, 2} : std::array<int, 6>{0, 2, 1, 1, 2, 3};
        for (int k : order) {
          out.positions.push_back(corner[k]);
          out.normals.push_back(n);
        }
      }
  } else if (b.shape == "sphere" || b.shape == "capsule") {
    const float r = b.scale * b.radius;
    const float hl = b.shape == "capsule" ? b.scale * b.half_length : 0.0f;
    std::vector<Eigen::Vector2f> profile, normal;
    const int steps = std::max(segments / 4, 2);
    arc(r, -hl, -1, steps, true, profile, normal);  // south pole to the lower equator
    arc(r, hl, 1, steps, false, profile, normal);   // upper equator to the north pole
    revolve(profile, normal, segments, out);
  } else {
    for (const auto& t : b.triangles) {
      const Eigen::Vector3f p0 = b.scale * b.vertices[t[0]], p1 = b.scale * b.vertices[t[1]],
                            p2 = b.scale * b.vertices[t[2]];
      Eigen::Vector3f n = (p1 - p0).cross(p2 - p0);
      if (n.squaredNorm() < 1e-20f) continue;  // a degenerate triangle draws nothing
      n.normalize();
      for (const auto& p : {p0, p1, p2}) {
        out.positions.push_back(p);
        out.normals.push_back(n);
      }
    }
  }
  return out;
}

Ray pick_ray(const Eigen::Matrix4f& view, const Eigen::Matrix4f& projection,
             const Eigen::Vector2f& pixel, int width, int height) {
  const Eigen::Matrix4f inverse = (projection * view).inverse();
  const float x = 2.0f * pixel.x() / float(std::max(width, 1)) - 1.0f;
  const float y = 1.0f - 2.0f * pixel.y() / float(std::max(height, 1));
  const Eigen::Vector4f near = inverse * Eigen::Vector4f(x, y, -1, 1);
  const Eigen::Vector4f far = inverse * Eigen::Vector4f(x, y, 1, 1);
  const Eigen::Vector3f a = near.head<3>() / near.w(), b = far.head<3>() / far.w();
  return {a, (b - a).normalized()};
}

std::optional<float> ray_hit(const Ray& ray, const BodyModel& body, const Eigen::Quaternionf& box) {
  const Ray r = to_body(ray, body, box);
  if (body.shape == "box") return hit_box(r, body.half_extents);
  if (body.shape == "sphere") return hit_sphere(r, Eigen::Vector3f::Zero(), body.radius);
  if (body.shape == "capsule") {
    const Eigen::Vector3f axis(0, body.half_length, 0);
    return nearer(hit_cylinder_side(r, body.radius, body.half_length),
                  nearer(hit_sphere(r, axis, body.radius), hit_sphere(r, -axis, body.radius)));
  }
  std::optional<float> best;
  for (const auto& t : body.triangles)
    best = nearer(best,
                  hit_triangle(r, body.vertices[t[0]], body.vertices[t[1]], body.vertices[t[2]]));
  return best;
}

std::optional<Pick> pick_body(const Ray& ray, const std::vector<BodyModel>& bodies,
                              const Eigen::Quaternionf& box, bool any) {
  std::optional<Pick> best;
  for (const auto& b : bodies) {
    if (!any && !b.movable()) continue;
    const auto t = ray_hit(ray, b, box);
    if (t && (!best || *t < best->distance)) best = Pick{b.id, *t, ray.origin + *t * ray.direction};
  }
  return best;
}

BodyDrag::BodyDrag(const Pick& pick, const BodyModel& body, const Eigen::Vector3f& camera_forward,
                   const Eigen::Quaternionf& box, const Eigen::Vector3f& box_size)
    : id_(pick.id),
      plane_point_(pick.point),
      plane_normal_(camera_forward.normalized()),
      offset_(body.position - box.conjugate() * pick.point),
      last_position_(body.position),
      box_(box) {
  limit_ = (0.5f * box_size.array() - body.bounding_radius()).cwiseMax(0.0f).matrix();
}

std::optional<BodyDrag::Target> BodyDrag::update(const Ray& ray, float seconds) {
  const float facing = ray.direction.dot(plane_normal_);
  if (std::abs(facing) < 1e-6f) return std::nullopt;
  const float t = (plane_point_ - ray.origin).dot(plane_normal_) / facing;
  if (!(t >= 0)) return std::nullopt;
  const Eigen::Vector3f hit = ray.origin + t * ray.direction;
  Target out;
  out.position = (box_.conjugate() * hit + offset_).cwiseMax(-limit_).cwiseMin(limit_);
  out.velocity = seconds > 0 ? Eigen::Vector3f((out.position - last_position_) / seconds)
                             : Eigen::Vector3f::Zero();
  last_position_ = out.position;
  return out;
}

}  // namespace sph::viewer
