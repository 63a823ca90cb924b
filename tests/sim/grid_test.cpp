#include "neighbour_grid.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <random>
#include <set>

#include "sph/particles.h"

namespace sph {
namespace {

// For every particle, the candidates of the 27 cells must contain every particle within h.
void expect_grid_finds_all(std::vector<Eigen::Vector3f> pts, float h) {
  Particles ps;
  ps.resize(pts.size());
  ps.position = pts;
  for (std::size_t i = 0; i < pts.size(); ++i) {
    ps.velocity[i] = pts[i] * 2;  // tags to check that arrays stay aligned
    ps.density[i] = float(i);
    ps.pressure[i] = pts[i].x();
  }
  NeighbourGrid grid;
  std::vector<std::uint32_t> order;
  grid.build(ps.position, h, order);
  ps.reorder(order);
  for (std::size_t i = 0; i < ps.size(); ++i) {
    ASSERT_EQ(ps.velocity[i], ps.position[i] * 2) << "arrays out of step after reorder";
    ASSERT_EQ(ps.position[i], pts[std::size_t(ps.density[i])]);
    ASSERT_EQ(ps.pressure[i], ps.position[i].x());
  }
  // Cell of each particle in the new order.
  std::vector<int> cell(ps.size());
  for (int c = 0; c < grid.cell_count(); ++c)
    for (std::uint32_t i = grid.cell_begin(c); i < grid.cell_end(c); ++i) cell[i] = c;
  for (std::size_t i = 0; i < ps.size(); ++i) {
    std::set<std::uint32_t> brute, found;
    for (std::size_t j = 0; j < ps.size(); ++j)
      if ((ps.position[i] - ps.position[j]).squaredNorm() < h * h) brute.insert(std::uint32_t(j));
    std::array<IndexRange, 9> ranges;
    const int nr = grid.neighbour_ranges(cell[i], ranges);
    for (int r = 0; r < nr; ++r)
      for (std::uint32_t j = ranges[r].begin; j < ranges[r].end; ++j)
        if ((ps.position[i] - ps.position[j]).squaredNorm() < h * h) found.insert(j);
    ASSERT_EQ(brute, found) << "particle " << i;
  }
}

TEST(NeighbourGrid, MatchesBruteForceOnRandomPoints) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> u(-0.5f, 0.5f);
  std::vector<Eigen::Vector3f> pts(1500);
  for (auto& p : pts) p = {u(rng), u(rng), u(rng)};
  expect_grid_finds_all(pts, 0.08f);
}

TEST(NeighbourGrid, MatchesBruteForceWhenAllShareOneCell) {
  std::mt19937 rng(8);
  std::uniform_real_distribution<float> u(0.0f, 0.01f);
  std::vector<Eigen::Vector3f> pts(400);
  for (auto& p : pts) p = {u(rng), u(rng), u(rng)};
  pts[3] = pts[5];  // two particles at one position
  expect_grid_finds_all(pts, 0.05f);
}

TEST(NeighbourGrid, MatchesBruteForceOnSpreadOutPoints) {
  // Far apart: the grid widens its cells to stay small; pairs still found.
  std::mt19937 rng(9);
  std::uniform_real_distribution<float> u(-100.0f, 100.0f);
  std::vector<Eigen::Vector3f> pts(300);
  for (auto& p : pts) p = {u(rng), u(rng), u(rng)};
  for (int k = 0; k < 20; ++k) pts.push_back(pts[k] + Eigen::Vector3f(0.01f, 0, 0));
  expect_grid_finds_all(pts, 0.05f);
}

TEST(NeighbourGrid, CellsAreSortedAndCoverEveryParticle) {
  std::mt19937 rng(10);
  std::uniform_real_distribution<float> u(-0.5f, 0.5f);
  std::vector<Eigen::Vector3f> pts(30000);  // above the parallel threshold
  for (auto& p : pts) p = {u(rng), u(rng), u(rng)};
  NeighbourGrid grid;
  std::vector<std::uint32_t> order;
  grid.build(pts, 0.05f, order);
  std::vector<std::uint32_t> sorted = order;
  std::sort(sorted.begin(), sorted.end());
  for (std::size_t i = 0; i < sorted.size(); ++i) ASSERT_EQ(sorted[i], i);  // a permutation
  EXPECT_EQ(grid.cell_end(grid.cell_count() - 1), pts.size());
  for (int c = 0; c < grid.cell_count(); ++c)
    for (std::uint32_t i = grid.cell_begin(c); i < grid.cell_end(c); ++i)
      ASSERT_EQ(grid.cell_of(pts[order[i]]), std::uint32_t(c));
}

}  // namespace
}  // namespace sph
