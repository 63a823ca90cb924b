#include "sph/particles.h"

#include <stdexcept>
#include <string>
#include <utility>

#include "parallel.h"

namespace sph {
namespace {

// out[i] = values[order[i]] for every array at once (one parallel loop), then the arrays swap
// their storage with out's.
template <class... T>
void permute(std::span<const std::uint32_t> order,
             std::pair<std::vector<T>*, std::vector<T>*>... arrays) {
  (arrays.second->resize(order.size()), ...);
  const std::ptrdiff_t n = std::ptrdiff_t(order.size());
#pragma omp parallel for schedule(static) if (n > kParallelAbove)
  for (std::ptrdiff_t i = 0; i < n; ++i) {
    const std::uint32_t from = order[i];
    (((*arrays.second)[i] = (*arrays.first)[from]), ...);
  }
  (arrays.first->swap(*arrays.second), ...);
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

void Particles::reorder(std::span<const std::uint32_t> order, Particles* scratch, Carry carry) {
  if (order.size() != size())
    throw std::invalid_argument("Particles::reorder: permutation has " +
                                std::to_string(order.size()) + " entries for " +
                                std::to_string(size()) + " particles");
  Particles local;
  Particles& out = scratch != nullptr && scratch != this ? *scratch : local;
  // Every attribute array is permuted here and nowhere else, so they cannot drift apart.
  const auto motion = [&](auto... more) {
    permute(order, std::pair{&position, &out.position}, std::pair{&velocity, &out.velocity},
            std::pair{&accel, &out.accel}, more...);
  };
  switch (carry) {
    case Carry::all:
      motion(std::pair{&density, &out.density}, std::pair{&pressure, &out.pressure},
             std::pair{&dfsph_density_kappa, &out.dfsph_density_kappa},
             std::pair{&dfsph_divergence_kappa, &out.dfsph_divergence_kappa});
      break;
    case Carry::motion:
      motion();
      break;
    case Carry::motion_and_dfsph:
      motion(std::pair{&dfsph_density_kappa, &out.dfsph_density_kappa},
             std::pair{&dfsph_divergence_kappa, &out.dfsph_divergence_kappa});
      break;
  }
}

}  // namespace sph
