// The neighbour lists the density pass builds (neighbour_list.h) and the force pass that reads
// them (force_stage.cpp), against direct sums over every pair of fluid and wall ghosts, on a
// jittered cluster in a box corner (ghosts behind three walls, pairs inside the core r*).
#include <gtest/gtest.h>
#include <omp.h>

#include <algorithm>
#include <random>
#include <set>

#include "fluid_fill.h"
#include "stage_state.h"
#include "stages.h"

namespace sph {
namespace {

struct Corner : StageState {
  // side^3 particles at spacing d = h/2 from the box's low corner, jittered by jitter * d (0.45:
  // some pairs closer than r* = 0.89 d), random velocities; a unit box, so the far walls are
  // out of reach.
  Corner(int side, float jitter, unsigned seed) {
    const float h = kernels.density.h, d = h / 2;
    mass = calibrated_mass(1000.0f, Eigen::Vector3f::Constant(d), kernels.density);
    params.viscosity = 2.0;
    params.clamp_negative_pressure = 0;  // both signs of pressure take part
    box.half_size = Eigen::Vector3f::Constant(0.5f);
    buffers.resize(std::size_t(std::max(1, omp_get_max_threads())));
    std::mt19937 rng(seed);
    std::uniform_real_distribution<float> u(-1, 1);
    ps.resize(std::size_t(side * side * side));
    std::size_t k = 0;
    for (int x = 0; x < side; ++x)
      for (int y = 0; y < side; ++y)
        for (int z = 0; z < side; ++z, ++k) {
          const Eigen::Vector3f lattice = d * Eigen::Vector3f(x + 0.5f, y + 0.5f, z + 0.5f);
          const Eigen::Vector3f p = lattice + jitter * d * Eigen::Vector3f(u(rng), u(rng), u(rng));
          ps.position[k] = p.cwiseMax(0.01f * d) - box.half_size;  // inside the corner's walls
          ps.velocity[k] = Eigen::Vector3f(u(rng), u(rng), u(rng));
        }
  }
  // Position, velocity, 1/rho and p/rho of index j of the lists' index space.
  struct Point {
    Eigen::Vector3d x, v;
    double inv_rho, p_rho;
  };
  Point point(std::uint32_t j) const {
    const std::uint32_t n = std::uint32_t(ps.size());
    const FluidFields& src = j < n ? fields : ghosts.fields;
    const std::uint32_t k = j < n ? j : j - n;
    const Eigen::Vector3d v =
        j < n ? ps.velocity[k].cast<double>() : Eigen::Vector3d(src.vx[k], src.vy[k], src.vz[k]);
    return {Eigen::Vector3d(src.x[k], src.y[k], src.z[k]), v, src.inv_density[k],
            src.pressure_density[k]};
  }
};

TEST(NeighbourList, HoldsExactlyThePairsWithinHIncludingWallGhosts) {
  Corner c(9, 0.45f, 3);
  StageContext ctx = c.ctx();
  sort_by_cell(ctx);
  compute_density(ctx);
  const NeighbourList& lists = c.lists;
  const std::uint32_t n = std::uint32_t(c.ps.size());
  ASSERT_GT(c.ghosts.size(), 0u);
  ASSERT_EQ(lists.fluid_count(), n);
  ASSERT_EQ(lists.ghost_count(), c.ghosts.size());
  const double h2 = double(c.kernels.density.h2);
  std::size_t pairs = 0, ghost_pairs = 0;
  for (std::uint32_t i = 0; i < n; ++i) {
    const Eigen::Vector3d xi = c.point(i).x;
    std::multiset<std::uint32_t> expected;
    for (std::uint32_t j = 0; j < lists.dummy(); ++j)
      if ((c.point(j).x - xi).squaredNorm() < h2) expected.insert(j);
    const auto list = lists.of(i);
    const std::multiset<std::uint32_t> got(list.begin(), list.end());
    ASSERT_EQ(got, expected) << "particle " << i;
    ASSERT_EQ(lists.padded_count(i) % NeighbourList::kPadding, 0u);
    ASSERT_GE(lists.padded_count(i), list.size());
    ASSERT_LT(lists.padded_count(i), list.size() + NeighbourList::kPadding);
    for (std::uint32_t q = std::uint32_t(list.size()); q < lists.padded_count(i); ++q)
      ASSERT_EQ(lists.padded(i)[q], lists.dummy()) << "padding of particle " << i;
    pairs += list.size();
    for (const std::uint32_t j : list) ghost_pairs += j >= n;
  }
  EXPECT_EQ(lists.pair_count(), pairs);
  EXPECT_GT(ghost_pairs, n);  // the corner's particles see many images
}

// The density and accelerations the stages left in c against the direct sums over all pairs.
void expect_direct_sums(const Corner& c) {
  const std::uint32_t n = std::uint32_t(c.ps.size());
  const DensityKernel& w = c.kernels.density;
  const ViscosityKernel& visc = c.kernels.viscosity;
  const double m = c.mass, k = c.params.stiffness, rho0 = c.params.rest_density;
  const double mu = c.params.viscosity, g = c.params.gravity;
  int close_pairs = 0;
  double worst_rho = 0, worst_a = 0, largest_a = 0;
  for (std::uint32_t i = 0; i < n; ++i) {
    const Corner::Point pi = c.point(i);
    double rho = 0;
    for (std::uint32_t j = 0; j < c.lists.dummy(); ++j)
      rho += m * w.value(float((c.point(j).x - pi.x).squaredNorm()));
    worst_rho = std::max(worst_rho, std::abs(c.ps.density[i] - rho) / rho);
    const double p_i = k * (rho - rho0);
    Eigen::Vector3d f = Eigen::Vector3d::Zero();
    for (std::uint32_t j = 0; j < c.lists.dummy(); ++j) {
      const Corner::Point pj = c.point(j);
      const Eigen::Vector3d r = pi.x - pj.x;
      if (r.squaredNorm() >= double(w.h2) || j == i) continue;
      close_pairs += r.squaredNorm() < double(w.core2);
      const Eigen::Vector3d grad = w.gradient(r.cast<float>()).cast<double>();
      f -= m * (p_i * pj.inv_rho + pj.p_rho) * grad;
      f += mu * m * pj.inv_rho * double(visc.laplacian(float(r.norm()))) * (pj.v - pi.v);
    }
    const Eigen::Vector3d a = f / rho + Eigen::Vector3d(0, -g, 0);
    worst_a = std::max(worst_a, (c.ps.accel[i].cast<double>() - a).norm());
    largest_a = std::max(largest_a, a.norm());
  }
  EXPECT_GT(close_pairs, 10) << "the cluster should test the core's second pass";
  EXPECT_LT(worst_rho, 1e-5);
  EXPECT_LT(worst_a, 1e-4 * largest_a) << "largest |a| " << largest_a;
}

TEST(NeighbourList, DensityAndAccelerationsMatchTheDirectSums) {
  Corner c(9, 0.45f, 4);
  StageContext ctx = c.ctx();
  sort_by_cell(ctx);
  compute_density(ctx);
  compute_forces(ctx, true, false);
  expect_direct_sums(c);
}

// A sub-step whose density pass built no lists (DFSPH's): compute_forces must not read the last
// sub-step's, which name other particles since the sort.
TEST(NeighbourList, ForcesMakeTheirOwnListsWhenTheDensityPassMadeNone) {
  Corner c(9, 0.45f, 6);
  StageContext ctx = c.ctx();
  sort_by_cell(ctx);
  compute_density(ctx);
  compute_forces(ctx, true, false);
  std::mt19937 rng(9);
  std::uniform_real_distribution<float> u(-1, 1);
  const float d = c.kernels.density.h / 2;
  for (auto& x : c.ps.position)
    x = (x + 0.3f * d * Eigen::Vector3f(u(rng), u(rng), u(rng)))
            .cwiseMax(-c.box.half_size + Eigen::Vector3f::Constant(0.01f * d));
  sort_by_cell(ctx);
  StageContext without = c.ctx();
  without.neighbours = nullptr;
  compute_density(without);
  EXPECT_FALSE(c.lists.current());
  compute_forces(ctx, true, false);
  EXPECT_TRUE(c.lists.current());
  expect_direct_sums(c);
}

TEST(NeighbourList, ForcesWithoutListsAreRefused) {
  Corner c(3, 0.1f, 5);
  StageContext ctx = c.ctx();
  ctx.neighbours = nullptr;
  sort_by_cell(ctx);
  compute_density(ctx);
  EXPECT_THROW(compute_forces(ctx, true, false), std::logic_error);
}

}  // namespace
}  // namespace sph
