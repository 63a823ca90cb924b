#include "integrate_stage.h"

#include <algorithm>
#include <cmath>
#include <vector>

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

double deepest_water(const Particles& ps, float bin_x, float bin_z, float particle_volume) {
  const std::size_t n = ps.size();
  if (n == 0 || !(bin_x > 0) || !(bin_z > 0)) return 0;
  const auto finite = [&](std::size_t i) { return ps.position[i].allFinite(); };
  float x0 = HUGE_VALF, x1 = -HUGE_VALF, y0 = HUGE_VALF, y1 = -HUGE_VALF, z0 = HUGE_VALF,
        z1 = -HUGE_VALF;
  for (std::size_t i = 0; i < n; ++i) {
    if (!finite(i)) continue;  // the integrator's guard deals with it
    const Eigen::Vector3f& p = ps.position[i];
    x0 = std::min(x0, p.x()), x1 = std::max(x1, p.x());
    y0 = std::min(y0, p.y()), y1 = std::max(y1, p.y());
    z0 = std::min(z0, p.z()), z1 = std::max(z1, p.z());
  }
  if (!(x1 >= x0)) return 0;  // no finite particle
  // Bins one lattice cell wide; each particle shared among the four nearest bins' centres by its
  // distances (cloud in cell), so a lattice of these cells fills each bin with one column
  // whatever its offset; then windows of 3 x 3 bins.
  x0 -= bin_x, z0 -= bin_z;
  const double cols_x = double(x1 - x0) / bin_x + 2, cols_z = double(z1 - z0) / bin_z + 2;
  // Water spread thin over a wide box: rather than a grid far larger than the particle count,
  // the particles' height plus two cells, which is never less than the depth.
  if (cols_x * cols_z > 16.0 * double(n) + 4096.0)
    return double(y1 - y0) + 2.0 * std::max(bin_x, bin_z);
  const int nx = int(cols_x), nz = int(cols_z);
  std::vector<float> count(std::size_t(nx) * std::size_t(nz), 0.0f);
  const auto at = [nx](int ix, int iz) {
    return std::size_t(iz) * std::size_t(nx) + std::size_t(ix);
  };
  for (std::size_t i = 0; i < n; ++i) {
    if (!finite(i)) continue;
    const float fx = (ps.position[i].x() - x0) / bin_x - 0.5f;
    const float fz = (ps.position[i].z() - z0) / bin_z - 0.5f;
    const int ix = std::clamp(int(fx), 0, nx - 2), iz = std::clamp(int(fz), 0, nz - 2);
    const float tx = std::clamp(fx - float(ix), 0.0f, 1.0f),
                tz = std::clamp(fz - float(iz), 0.0f, 1.0f);
    count[at(ix, iz)] += (1 - tx) * (1 - tz);
    count[at(ix + 1, iz)] += tx * (1 - tz);
    count[at(ix, iz + 1)] += (1 - tx) * tz;
    count[at(ix + 1, iz + 1)] += tx * tz;
  }
  float most = 0;
  for (int iz = 0; iz < nz; ++iz)
    for (int ix = 0; ix < nx; ++ix) {
      float sum = 0;
      for (int jz = std::max(0, iz - 1); jz <= std::min(nz - 1, iz + 1); ++jz)
        for (int jx = std::max(0, ix - 1); jx <= std::min(nx - 1, ix + 1); ++jx)
          sum += count[at(jx, jz)];
      most = std::max(most, sum);
    }
  return double(most) * particle_volume / (9.0 * double(bin_x) * double(bin_z));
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
