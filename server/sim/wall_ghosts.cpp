#include "wall_ghosts.h"

#include <omp.h>

#include <algorithm>

#include "parallel.h"

namespace sph {

void WallGhosts::build(const Particles& ps, const Container& box, float h,
                       const NeighbourGrid& grid, float slip) {
  const float tangential = 2 * slip - 1;
  const bool rotated = box.rotated(), moving = box.moving();
  const Eigen::Matrix3f world_from_box = box.orientation.toRotationMatrix();
  const Eigen::Matrix3f box_from_world = world_from_box.transpose();
  const Eigen::Vector3f half = box.half_size;
  const Eigen::Vector3f omega = box.angular_velocity;
  const std::ptrdiff_t n = std::ptrdiff_t(ps.size());
  const int cells = grid.cell_count();
  // Each thread makes the images of its static share of the particles, then the ghosts are
  // counting-sorted on the grid as the grid sorts the fluid (cell-major, thread-minor offsets):
  // the result is the same for any number of threads.
  const int threads = n > kParallelAbove ? std::max(1, omp_get_max_threads()) : 1;
  if (drafts_.size() < std::size_t(threads)) drafts_.resize(std::size_t(threads));
  thread_counts_.assign(std::size_t(threads) * std::size_t(cells), 0);
  cell_start.assign(std::size_t(cells) + 1, 0);
#pragma omp parallel num_threads(threads)
  {
    const int t = omp_get_thread_num(), nt = omp_get_num_threads();
    std::vector<Draft>& out = drafts_[std::size_t(t)];
    out.clear();
    for (std::ptrdiff_t i = n * t / nt; i < n * (t + 1) / nt; ++i) {
      const Eigen::Vector3f x = ps.position[i];
      const Eigen::Vector3f p = rotated ? Eigen::Vector3f(box_from_world * x) : x;
      // Per axis, the walls within h: 0 none, else the mirror coordinate across the low/high wall.
      int count[3] = {0, 0, 0};
      float mirror[3][2];
      bool any = false;
      for (int a = 0; a < 3; ++a) {
        if (p[a] + half[a] < h) mirror[a][count[a]++] = -2 * half[a] - p[a];
        if (half[a] - p[a] < h) mirror[a][count[a]++] = 2 * half[a] - p[a];
        any |= count[a] > 0;
      }
      if (!any) continue;
      // Velocity relative to the walls, in the box frame (the walls turn with omega x r).
      const Eigen::Vector3f v = ps.velocity[i];
      const Eigen::Vector3f u = box_from_world * (moving ? Eigen::Vector3f(v - omega.cross(x)) : v);
      // Every combination of (keep, mirror...) per axis except keeping all three.
      for (int cz = 0; cz <= count[2]; ++cz)
        for (int cy = 0; cy <= count[1]; ++cy)
          for (int cx = 0; cx <= count[0]; ++cx) {
            if (cx == 0 && cy == 0 && cz == 0) continue;
            const int pick[3] = {cx, cy, cz};
            Eigen::Vector3f q = p, w = tangential * u;
            std::uint8_t flip = 0;
            for (int a = 0; a < 3; ++a)
              if (pick[a] > 0) {
                q[a] = mirror[a][pick[a] - 1];
                w[a] = -u[a];
                flip |= std::uint8_t(1u << a);
              }
            const Eigen::Vector3f xg = rotated ? Eigen::Vector3f(world_from_box * q) : q;
            Eigen::Vector3f vg = rotated || moving ? Eigen::Vector3f(world_from_box * w) : w;
            if (moving) vg += omega.cross(xg);
            out.push_back({xg, vg, std::uint32_t(i), grid.cell_of(xg), flip});
          }
    }
    if (t == 0)
      for (std::size_t k = 0; k < body_positions.size(); ++k)
        out.push_back({body_positions[k], body_velocities[k], kBodyEntry | std::uint32_t(k),
                       grid.cell_of(body_positions[k]), 0});
    std::uint32_t* counts = thread_counts_.data() + std::size_t(t) * std::size_t(cells);
    for (const Draft& d : out) ++counts[d.cell];
#pragma omp barrier
#pragma omp single
    {
      std::uint32_t running = 0;
      for (int c = 0; c < cells; ++c) {
        cell_start[std::size_t(c)] = running;
        for (int u = 0; u < nt; ++u) {
          std::uint32_t& slot =
              thread_counts_[std::size_t(u) * std::size_t(cells) + std::size_t(c)];
          const std::uint32_t here = slot;
          slot = running;
          running += here;
        }
      }
      cell_start[std::size_t(cells)] = running;
      source.resize(running);
      flips.resize(running);
      fields.resize(running);
    }
    for (const Draft& d : out) {
      const std::uint32_t slot = counts[d.cell]++;
      source[slot] = d.source;
      flips[slot] = d.flips;
      fields.x[slot] = d.position.x();
      fields.y[slot] = d.position.y();
      fields.z[slot] = d.position.z();
      fields.vx[slot] = d.velocity.x();
      fields.vy[slot] = d.velocity.y();
      fields.vz[slot] = d.velocity.z();
    }
  }
}

void WallGhosts::refresh_velocities(const FluidFields& fluid, const Container& box, float slip) {
  const float tangential = 2 * slip - 1;
  const bool rotated = box.rotated(), moving = box.moving();
  const Eigen::Matrix3f world_from_box = box.orientation.toRotationMatrix();
  const Eigen::Matrix3f box_from_world = world_from_box.transpose();
  const Eigen::Vector3f omega = box.angular_velocity;
  const std::ptrdiff_t n = std::ptrdiff_t(source.size());
  // DFSPH calls this after every velocity correction: parallel from a few thousand ghosts on.
#pragma omp parallel for schedule(static) if (n > kParallelAbove)
  for (std::ptrdiff_t k = 0; k < n; ++k) {
    const std::uint32_t s = source[k];
    if (s & kBodyEntry) continue;  // the body's velocity, set by build
    Eigen::Vector3f v(fluid.vx[s], fluid.vy[s], fluid.vz[s]);
    if (moving) v -= omega.cross(Eigen::Vector3f(fluid.x[s], fluid.y[s], fluid.z[s]));
    const Eigen::Vector3f u = rotated ? Eigen::Vector3f(box_from_world * v) : v;
    Eigen::Vector3f w;
    for (int a = 0; a < 3; ++a) w[a] = (flips[k] >> a) & 1u ? -u[a] : tangential * u[a];
    Eigen::Vector3f vg = rotated ? Eigen::Vector3f(world_from_box * w) : w;
    if (moving) vg += omega.cross(Eigen::Vector3f(fields.x[k], fields.y[k], fields.z[k]));
    fields.vx[k] = vg.x();
    fields.vy[k] = vg.y();
    fields.vz[k] = vg.z();
  }
}

void WallGhosts::copy_from_sources(const FluidFields& fluid) {
  const std::ptrdiff_t n = std::ptrdiff_t(source.size());
#pragma omp parallel for schedule(static) if (n > kParallelAbove)
  for (std::ptrdiff_t k = 0; k < n; ++k) {
    if (source[k] & kBodyEntry) continue;  // Bodies sets these
    fields.inv_density[k] = fluid.inv_density[source[k]];
    fields.pressure_density[k] = fluid.pressure_density[source[k]];
  }
}

}  // namespace sph
