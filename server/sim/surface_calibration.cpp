#include "surface_calibration.h"

#include <omp.h>

#include <cmath>
#include <map>
#include <mutex>
#include <numbers>
#include <stdexcept>
#include <string>

#include "fluid_fill.h"
#include "stages.h"

namespace sph {

namespace {

// |n| h in the top layer of a half-space simple cubic lattice at spacing d, volumes V = m/rho0.
float flat_layer_length_h(const Poly6Kernel& k, float spacing, float volume) {
  const int reach = int(std::ceil(k.h / spacing));
  double nz = 0;
  for (int a = -reach; a <= reach; ++a)
    for (int b = -reach; b <= reach; ++b)
      for (int c = 0; c <= reach; ++c) {  // the particle at the origin, its neighbours below
        const float dz = spacing * float(c);
        const float r2 = spacing * spacing * float(a * a + b * b) + dz * dz;
        if (r2 >= k.h2) continue;
        const float t = k.h2 - r2;
        nz += double(volume) * k.gradient_coef * t * t * dz;
      }
  return float(std::abs(nz) * k.h);
}

SurfaceCalibration measure(double support_ratio) {
  // Units scale out: d = 1 mm, rho0 = 1000.
  const float spacing = 1e-3f;
  const float h = float(support_ratio) * spacing;
  const Kernels kernels(h);
  Parameters p;
  p.rest_density = 1000;
  p.support_ratio = support_ratio;
  p.surface_tension = 1;
  p.surface_threshold = 0;
  const float mass =
      calibrated_mass(float(p.rest_density), Eigen::Vector3f::Constant(spacing), kernels.density);
  SurfaceCalibration out;
  out.layer_length_h = flat_layer_length_h(kernels.poly6, spacing, mass / float(p.rest_density));

  const float radius = 4 * h;
  const int reach = int(std::ceil(radius / spacing));
  std::vector<Eigen::Vector3f> lattice;
  for (int a = -reach; a <= reach; ++a)
    for (int b = -reach; b <= reach; ++b)
      for (int c = -reach; c <= reach; ++c) {
        const Eigen::Vector3f x = spacing * Eigen::Vector3f(float(a), float(b), float(c));
        if (x.norm() <= radius) lattice.push_back(x);
      }
  Particles particles;
  particles.resize(lattice.size());
  particles.position = lattice;
  for (auto& v : particles.velocity) v.setZero();
  Container box;
  box.half_size = Eigen::Vector3f::Constant(4 * radius);  // no wall within reach: no ghosts
  NeighbourGrid grid;
  FluidFields fields;
  std::vector<CandidateBuffer> buffers(static_cast<std::size_t>(omp_get_max_threads()));
  std::vector<std::uint32_t> order;
  std::vector<Eigen::Vector3f> accel;
  WallGhosts ghosts;
  SurfaceFields surface;
  StageContext ctx{particles, fields, grid, buffers, order,   accel, kernels,
                   mass,      p,      box,  ghosts,  surface, 1.0f,  out.layer_length_h};
  sort_by_cell(ctx);
  compute_density(ctx);
  compute_surface_tension(ctx);

  // The ball's radius from its volume: N particles of d^3 each.
  const double n = double(particles.size());
  const double r_eq =
      std::cbrt(3 * n * double(spacing) * spacing * spacing / (4 * std::numbers::pi));
  double inward = 0;  // sum of m a . (-x_hat), sigma = 1
  for (std::size_t i = 0; i < particles.size(); ++i) {
    const Eigen::Vector3f& x = particles.position[i];
    const float r = x.norm();
    if (r > 0) inward -= double(mass) * double(accel[i].dot(x / r));
  }
  const double wanted = 2 / r_eq * 4 * std::numbers::pi * r_eq * r_eq;  // (2 sigma / R) area
  if (!(inward > 0) || !std::isfinite(wanted / inward))
    throw std::runtime_error(
        "surface calibration: the lattice ball's surface force does not point "
        "inwards at support ratio " +
        std::to_string(support_ratio));
  out.weight = float(wanted / inward);
  return out;
}

}  // namespace

SurfaceCalibration surface_calibration(double support_ratio) {
  static std::mutex mutex;
  static std::map<double, SurfaceCalibration> known;
  const std::lock_guard lock(mutex);
  auto it = known.find(support_ratio);
  if (it == known.end()) it = known.emplace(support_ratio, measure(support_ratio)).first;
  return it->second;
}

}  // namespace sph
