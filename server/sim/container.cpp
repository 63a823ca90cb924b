#include "container.h"

#include <algorithm>

#include "parallel.h"

namespace sph {
namespace {

// Clamps p (box frame) into [-lim, lim] per axis and reflects the outward normal component of
// the relative velocity u. Returns how far p was moved (0 when it was inside), m.
inline float collide(Eigen::Vector3f& p, Eigen::Vector3f& u, const Eigen::Vector3f& lim, float e) {
  float moved = 0;
  for (int a = 0; a < 3; ++a) {
    if (p[a] > lim[a]) {
      moved = std::max(moved, p[a] - lim[a]);
      p[a] = lim[a];
      if (u[a] > 0) u[a] = -e * u[a];
    } else if (p[a] < -lim[a]) {
      moved = std::max(moved, -lim[a] - p[a]);
      p[a] = -lim[a];
      if (u[a] < 0) u[a] = -e * u[a];
    }
  }
  return moved;
}

}  // namespace

float enforce_container(const Container& box, Particles& ps) {
  const Eigen::Vector3f lim = (box.half_size.array() - box.margin).max(0.0f);
  const float e = box.restitution;
  const std::ptrdiff_t n = std::ptrdiff_t(ps.size());
  float deepest = 0;
  if (!box.rotated() && !box.moving()) {
#pragma omp parallel for schedule(static) reduction(max : deepest) if (n > kParallelAbove)
    for (std::ptrdiff_t i = 0; i < n; ++i)
      deepest = std::max(deepest, collide(ps.position[i], ps.velocity[i], lim, e));
    return deepest;
  }
  const Eigen::Matrix3f world_from_box = box.orientation.toRotationMatrix();
  const Eigen::Matrix3f box_from_world = world_from_box.transpose();
  const Eigen::Vector3f omega = box.angular_velocity;
  const bool moving = box.moving();
#pragma omp parallel for schedule(static) reduction(max : deepest) if (n > kParallelAbove)
  for (std::ptrdiff_t i = 0; i < n; ++i) {
    Eigen::Vector3f p = box_from_world * ps.position[i];
    if ((p.array().abs() <= lim.array()).all()) continue;
    // The wall at the particle moves with omega x r; collide with the velocity relative to it.
    const Eigen::Vector3f v = ps.velocity[i];
    Eigen::Vector3f u =
        box_from_world * (moving ? Eigen::Vector3f(v - omega.cross(ps.position[i])) : v);
    deepest = std::max(deepest, collide(p, u, lim, e));
    const Eigen::Vector3f x = world_from_box * p;
    ps.position[i] = x;
    ps.velocity[i] = world_from_box * u + (moving ? omega.cross(x) : Eigen::Vector3f::Zero());
  }
  return deepest;
}

int count_outside(const Container& box, const Particles& ps) {
  const Eigen::Matrix3f box_from_world = box.orientation.toRotationMatrix().transpose();
  const bool rotated = box.rotated();
  int outside = 0;
  const std::ptrdiff_t n = std::ptrdiff_t(ps.size());
#pragma omp parallel for reduction(+ : outside) schedule(static) if (n > kParallelAbove)
  for (std::ptrdiff_t i = 0; i < n; ++i) {
    const Eigen::Vector3f p =
        rotated ? Eigen::Vector3f(box_from_world * ps.position[i]) : ps.position[i];
    // NaN compares false, so a non-finite position counts as outside.
    if (!(p.array().abs() <= box.half_size.array()).all()) ++outside;
  }
  return outside;
}

}  // namespace sph
