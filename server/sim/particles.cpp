#include "sph/particles.h"

#include <stdexcept>
#include <string>

namespace sph {
namespace {

// new[i] = old[order[i]]; the scratch vector is swapped in, so the old storage is released.
template <class T>
void permute(std::vector<T>& values, std::span<const std::uint32_t> order) {
  std::vector<T> out(order.size());
  const std::ptrdiff_t n = std::ptrdiff_t(order.size());
#pragma omp parallel for schedule(static) if (n > 20000)
  for (std::ptrdiff_t i = 0; i < n; ++i) out[i] = values[order[i]];
  values.swap(out);
}

}  // namespace

void Particles::resize(std::size_t n) {
  position.resize(n, Eigen::Vector3f::Zero());
  velocity.resize(n, Eigen::Vector3f::Zero());
  accel.resize(n, Eigen::Vector3f::Zero());
  density.resize(n, 0.0f);
  pressure.resize(n, 0.0f);
  dfsph_density_kappa.resize(n, 0.0f);
  dfsph_divergence_kappa.resize(n, 0.0f);
}

void Particles::reorder(std::span<const std::uint32_t> order) {
  if (order.size() != size())
    throw std::invalid_argument("Particles::reorder: permutation has " +
                                std::to_string(order.size()) + " entries for " +
                                std::to_string(size()) + " particles");
  // Every attribute array is permuted here and nowhere else, so they cannot drift apart.
  permute(position, order);
  permute(velocity, order);
  permute(accel, order);
  permute(density, order);
  permute(pressure, order);
  permute(dfsph_density_kappa, order);
  permute(dfsph_divergence_kappa, order);
}

}  // namespace sph
