#include "integrate_stage.h"

#include <cmath>

#include "parallel.h"

namespace sph {

MotionBounds motion_bounds(const Particles& ps) {
  float v2 = 0, a2 = 0;
  const std::ptrdiff_t n = std::ptrdiff_t(ps.size());
#pragma omp parallel for reduction(max : v2, a2) schedule(static) if (n > kParallelAbove)
  for (std::ptrdiff_t i = 0; i < n; ++i) {
    v2 = std::max(v2, ps.velocity[i].squaredNorm());
    a2 = std::max(a2, ps.accel[i].squaredNorm());
  }
  return {std::sqrt(double(v2)), std::sqrt(double(a2))};
}

bool integrate(Particles& ps, float dt, float max_move) {
  const float max_move2 = max_move * max_move;
  int bad = 0;
  const std::ptrdiff_t n = std::ptrdiff_t(ps.size());
#pragma omp parallel for reduction(+ : bad) schedule(static) if (n > kParallelAbove)
  for (std::ptrdiff_t i = 0; i < n; ++i) {
    // Symplectic Euler: the new velocity moves the particle.
    const Eigen::Vector3f v = ps.velocity[i] + dt * ps.accel[i];
    const Eigen::Vector3f step = dt * v;
    ps.velocity[i] = v;
    ps.position[i] += step;
    // Written so that NaN fails the test: !(x <= y) is true for NaN.
    if (!(step.squaredNorm() <= max_move2) || !v.allFinite()) ++bad;
  }
  return bad == 0;
}

}  // namespace sph
