#include "wall_ghosts.h"

namespace sph {

void WallGhosts::build(const Particles& ps, const Container& box, float h,
                       const NeighbourGrid& grid, float slip) {
  const float tangential = 2 * slip - 1;
  scratch_flips_.clear();
  scratch_position_.clear();
  scratch_velocity_.clear();
  scratch_source_.clear();
  const bool rotated = box.rotated(), moving = box.moving();
  const Eigen::Matrix3f world_from_box = box.orientation.toRotationMatrix();
  const Eigen::Matrix3f box_from_world = world_from_box.transpose();
  const Eigen::Vector3f half = box.half_size;
  const Eigen::Vector3f omega = box.angular_velocity;
  for (std::size_t i = 0; i < ps.size(); ++i) {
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
          scratch_flips_.push_back(flip);
          const Eigen::Vector3f xg = rotated ? Eigen::Vector3f(world_from_box * q) : q;
          Eigen::Vector3f vg = rotated || moving ? Eigen::Vector3f(world_from_box * w) : w;
          if (moving) vg += omega.cross(xg);
          scratch_position_.push_back(xg);
          scratch_velocity_.push_back(vg);
          scratch_source_.push_back(std::uint32_t(i));
        }
  }
  // Counting sort of the ghosts on the fluid's grid.
  const std::size_t n = scratch_source_.size();
  const int cells = grid.cell_count();
  cell_start.assign(std::size_t(cells) + 1, 0);
  scratch_cell_.resize(n);
  for (std::size_t k = 0; k < n; ++k) {
    scratch_cell_[k] = grid.cell_of(scratch_position_[k]);
    ++cell_start[scratch_cell_[k] + 1];
  }
  for (int c = 0; c < cells; ++c) cell_start[c + 1] += cell_start[c];
  std::vector<std::uint32_t> next(cell_start.begin(), cell_start.end() - 1);
  source.resize(n);
  flips.resize(n);
  fields.resize(n);
  for (std::size_t k = 0; k < n; ++k) {
    const std::uint32_t slot = next[scratch_cell_[k]]++;
    source[slot] = scratch_source_[k];
    flips[slot] = scratch_flips_[k];
    fields.x[slot] = scratch_position_[k].x();
    fields.y[slot] = scratch_position_[k].y();
    fields.z[slot] = scratch_position_[k].z();
    fields.vx[slot] = scratch_velocity_[k].x();
    fields.vy[slot] = scratch_velocity_[k].y();
    fields.vz[slot] = scratch_velocity_[k].z();
  }
}

void WallGhosts::refresh_velocities(const FluidFields& fluid, const Container& box, float slip) {
  const float tangential = 2 * slip - 1;
  const bool rotated = box.rotated(), moving = box.moving();
  const Eigen::Matrix3f world_from_box = box.orientation.toRotationMatrix();
  const Eigen::Matrix3f box_from_world = world_from_box.transpose();
  const Eigen::Vector3f omega = box.angular_velocity;
  const std::ptrdiff_t n = std::ptrdiff_t(source.size());
#pragma omp parallel for schedule(static) if (n > 20000)
  for (std::ptrdiff_t k = 0; k < n; ++k) {
    const std::uint32_t s = source[k];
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
#pragma omp parallel for schedule(static) if (n > 20000)
  for (std::ptrdiff_t k = 0; k < n; ++k) {
    fields.inv_density[k] = fluid.inv_density[source[k]];
    fields.pressure_density[k] = fluid.pressure_density[source[k]];
  }
}

}  // namespace sph
