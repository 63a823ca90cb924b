#include "surface_calibration.h"

#include <omp.h>

#include <cmath>
#include <numbers>

#include "stages.h"

namespace sph {

float calibrate_surface_weight(const Kernels& kernels, float spacing, float mass,
                               const Parameters& params) {
  const float h = kernels.poly6.h;
  const float radius = 4 * h;
  const int reach = int(std::ceil(radius / spacing));
  Particles particles;
  std::vector<Eigen::Vector3f> lattice;
  for (int a = -reach; a <= reach; ++a)
    for (int b = -reach; b <= reach; ++b)
      for (int c = -reach; c <= reach; ++c) {
        const Eigen::Vector3f x = spacing * Eigen::Vector3f(float(a), float(b), float(c));
        if (x.norm() <= radius) lattice.push_back(x);
      }
  particles.resize(lattice.size());
  particles.position = lattice;
  for (auto& v : particles.velocity) v.setZero();

  Parameters p = params;
  p.surface_tension = 1;
  p.surface_threshold = 0;
  Container box;
  box.half_size = Eigen::Vector3f::Constant(4 * radius);  // no wall within reach: no ghosts
  NeighbourGrid grid;
  FluidFields fields;
  std::vector<CandidateBuffer> buffers(static_cast<std::size_t>(omp_get_max_threads()));
  std::vector<std::uint32_t> order;
  std::vector<Eigen::Vector3f> accel;
  WallGhosts ghosts;
  SurfaceFields surface;
  StageContext ctx{particles, fields, grid, buffers, order, accel, kernels, mass, p, box, ghosts,
                   surface,   1.0f};
  sort_by_cell(ctx);
  compute_density(ctx);
  compute_surface_tension(ctx);

  // The ball's radius from its volume: N particles of d^3 each.
  const double n = double(particles.size());
  const double r_eq = std::cbrt(3 * n * double(spacing) * spacing * spacing / (4 * std::numbers::pi));
  double inward = 0;  // sum of m a . (-x_hat), sigma = 1
  for (std::size_t i = 0; i < particles.size(); ++i) {
    const Eigen::Vector3f& x = particles.position[i];
    const float r = x.norm();
    if (r > 0) inward -= double(mass) * double(accel[i].dot(x / r));
  }
  const double wanted = 2 / r_eq * 4 * std::numbers::pi * r_eq * r_eq;  // (2 sigma / R) area
  return inward > 0 ? float(wanted / inward) : 1.0f;
}

}  // namespace sph
