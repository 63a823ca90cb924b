// DFSPH (dfsph_solver.h): the alpha factor and the two solves against a direct computation on
// small configurations (no walls: the box is far away), and bad solver settings refused.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <limits>
#include <random>

#include "dfsph_solver.h"
#include "fluid_fill.h"
#include "integrate_stage.h"
#include "sph/parameters.h"
#include "sph/simulation.h"
#include "stage_state.h"

namespace sph {
namespace {

// A small perturbed lattice cluster in a large box, with everything a StageContext needs.
struct Cluster : StageState {
  DfsphFields df;
  // side^3 particles at spacing d = h/2, positions jittered by jitter*d, velocities by speed.
  Cluster(int side, float jitter, float speed, unsigned seed = 5) {
    const float h = kernels.cubic.h, d = h / 2;
    mass = calibrated_mass(1000.0f, Eigen::Vector3f::Constant(d), kernels.cubic);
    params.solver = double(Solver::dfsph);
    box.half_size = Eigen::Vector3f::Constant(10.0f);
    buffers.resize(std::size_t(std::max(1, omp_get_max_threads())));
    std::mt19937 rng(seed);
    std::uniform_real_distribution<float> u(-1, 1);
    ps.resize(std::size_t(side * side * side));
    std::size_t k = 0;
    for (int x = 0; x < side; ++x)
      for (int y = 0; y < side; ++y)
        for (int z = 0; z < side; ++z, ++k) {
          ps.position[k] = d * Eigen::Vector3f(float(x), float(y), float(z)) +
                           jitter * d * Eigen::Vector3f(u(rng), u(rng), u(rng));
          ps.velocity[k] = speed * Eigen::Vector3f(u(rng), u(rng), u(rng));
        }
    StageContext c = ctx();
    sort_by_cell(c);
    compute_density(c, kernels.cubic, df);
    compute_alpha(c, df);
  }
  // sum_j m (v_i - v_j) . grad W_ij by the scalar kernel, in double.
  double rate(std::size_t i) const {
    double sum = 0;
    for (std::size_t j = 0; j < ps.size(); ++j) {
      const Eigen::Vector3f g = kernels.cubic.gradient(ps.position[i] - ps.position[j]);
      sum += mass * double((ps.velocity[i] - ps.velocity[j]).dot(g));
    }
    return sum;
  }
  // The mean of max(D rho/Dt, 0) over the particles with a full neighbourhood.
  double mean_positive_rate() const {
    double sum = 0;
    for (std::size_t i = 0; i < ps.size(); ++i) sum += std::max(rate(i), 0.0);
    return sum / double(ps.size());
  }
};

TEST(Dfsph, AlphaMatchesTheDirectSum) {
  Cluster c(6, 0.2f, 0.0f);
  int checked = 0;
  for (std::size_t i = 0; i < c.ps.size(); ++i) {
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    double squares = 0;
    for (std::size_t j = 0; j < c.ps.size(); ++j) {
      const Eigen::Vector3d g =
          (c.mass * c.kernels.cubic.gradient(c.ps.position[i] - c.ps.position[j])).cast<double>();
      sum += g;
      squares += g.squaredNorm();
    }
    const double expected = c.ps.density[i] / (sum.squaredNorm() + squares);  // 2015, eq. 11
    ASSERT_GT(c.df.alpha[i], 0.0f);
    EXPECT_NEAR(c.df.alpha[i], expected, 1e-3 * expected) << "particle " << i;
    ++checked;
  }
  EXPECT_EQ(checked, 216);
}

// The solver's density pass against the direct sum of the cubic spline, and rho0 inside a
// lattice at rest (the mass calibrated to that kernel).
TEST(Dfsph, DensityIsTheCubicSplineSum) {
  Cluster c(6, 0.2f, 0.0f);
  for (std::size_t i = 0; i < c.ps.size(); ++i) {
    double sum = 0;
    for (std::size_t j = 0; j < c.ps.size(); ++j)
      sum += c.mass * c.kernels.cubic.value((c.ps.position[i] - c.ps.position[j]).squaredNorm());
    EXPECT_NEAR(c.ps.density[i], sum, 2e-4 * sum) << "particle " << i;
  }
  Cluster lattice(7, 0.0f, 0.0f);
  const Eigen::Vector3f centre = Eigen::Vector3f::Constant(3 * lattice.kernels.cubic.h / 2);
  int found = 0;
  for (std::size_t i = 0; i < lattice.ps.size(); ++i)
    if ((lattice.ps.position[i] - centre).norm() < 1e-5f) {
      EXPECT_NEAR(lattice.ps.density[i], 1000.0f, 0.01f);
      ++found;
    }
  EXPECT_EQ(found, 1);
}

TEST(Dfsph, LoneParticleHasNoAlpha) {
  Cluster c(1, 0.0f, 0.0f);
  EXPECT_EQ(c.df.alpha[0], 0.0f);
}

TEST(Dfsph, DivergenceSolveLowersTheDivergenceAndKeepsMomentum) {
  Cluster c(8, 0.1f, 0.05f);
  Eigen::Vector3d before = Eigen::Vector3d::Zero();
  for (const auto& v : c.ps.velocity) before += v.cast<double>();
  const double rate0 = c.mean_positive_rate();
  StageContext ctx = c.ctx();
  const SolveResult r = divergence_solve(ctx, c.df, 0.004, 1e-6, 30, false);
  const double rate1 = c.mean_positive_rate();
  EXPECT_GT(r.iterations, 0);
  EXPECT_LT(rate1, 0.5 * rate0) << "mean positive D rho/Dt " << rate0 << " -> " << rate1;
  // Pair corrections are antisymmetric: total momentum does not change (no walls here).
  Eigen::Vector3d after = Eigen::Vector3d::Zero();
  double speed = 0;
  for (const auto& v : c.ps.velocity) {
    after += v.cast<double>();
    speed += v.norm();
  }
  EXPECT_LT((after - before).norm(), 1e-4 * speed);
}

TEST(Dfsph, DensitySolveReachesItsTolerance) {
  // A cluster squeezed by an inward velocity field: the predicted density after dt is too high.
  Cluster c(8, 0.05f, 0.0f);
  const Eigen::Vector3f centre = Eigen::Vector3f::Constant(3.5f * c.kernels.cubic.h / 2);
  for (std::size_t i = 0; i < c.ps.size(); ++i)
    c.ps.velocity[i] = -2.0f * (c.ps.position[i] - centre);
  StageContext ctx = c.ctx();
  const double dt = 0.004, tol = 1e-3;
  const SolveResult r = density_solve(ctx, c.df, dt, tol, 200, false);
  EXPECT_FALSE(r.capped);
  EXPECT_LE(r.error, tol);
  EXPECT_GT(r.iterations, 0);
  // Independent check: the mean compression rho + dt D rho/Dt - rho0 over the compressed
  // particles, by the scalar kernel, is at the tolerance (the solve measures it in float).
  double compressed = 0;
  for (std::size_t i = 0; i < c.ps.size(); ++i)
    compressed += std::max(c.ps.density[i] + dt * c.rate(i) - 1000.0, 0.0);
  EXPECT_LT(compressed / double(c.ps.size()) / 1000.0, 2 * tol);
}

TEST(Dfsph, WarmStartCutsIterations) {
  // The same compression solved twice from the same state: the second time starting from the
  // first solve's stiffness needs fewer corrections.
  auto squeeze = [](Cluster& c) {
    const Eigen::Vector3f centre = Eigen::Vector3f::Constant(3.5f * c.kernels.cubic.h / 2);
    for (std::size_t i = 0; i < c.ps.size(); ++i)
      c.ps.velocity[i] = -2.0f * (c.ps.position[i] - centre);
  };
  Cluster c(8, 0.05f, 0.0f);
  squeeze(c);
  StageContext ctx = c.ctx();
  const SolveResult cold = density_solve(ctx, c.df, 0.004, 1e-4, 500, false);
  squeeze(c);  // same velocities again; kappa kept from the first solve
  const SolveResult warm = density_solve(ctx, c.df, 0.004, 1e-4, 500, true);
  EXPECT_FALSE(cold.capped);
  EXPECT_LT(warm.iterations, cold.iterations / 2)
      << "cold " << cold.iterations << ", warm " << warm.iterations;
}

// A column side x height x side on the lattice at rest on the floor of a box that fits it
// (walls half a spacing away, the top open), falling at g dt: the first step of still water, whose
// density solve must build the hydrostatic pressure from nothing.
struct Column : StageState {
  DfsphFields df;
  Column(int side, int height, float dt) {
    const float h = kernels.cubic.h, d = h / 2;
    mass = calibrated_mass(1000.0f, Eigen::Vector3f::Constant(d), kernels.cubic);
    params.solver = double(Solver::dfsph);
    box.half_size = Eigen::Vector3f(side * d / 2, height * d, side * d / 2);
    buffers.resize(std::size_t(std::max(1, omp_get_max_threads())));
    ps.resize(std::size_t(side * side * height));
    std::size_t k = 0;
    for (int x = 0; x < side; ++x)
      for (int y = 0; y < height; ++y)
        for (int z = 0; z < side; ++z, ++k) {
          ps.position[k] = -box.half_size + d * Eigen::Vector3f(x + 0.5f, y + 0.5f, z + 0.5f);
          ps.velocity[k] = Eigen::Vector3f(0, -9.81f * dt, 0);
        }
    StageContext c = ctx();
    sort_by_cell(c);
    compute_density(c, kernels.cubic, df);
    compute_alpha(c, df);
  }
};

// The density solve by conjugate gradients (four Jacobi corrections, then conjugate gradients:
// dfsph_solver.h, SolveMethod; not the default) reaches the same tolerance as the papers' Jacobi
// iteration from the same state, in fewer corrections on a deep column: its smooth, column-deep
// pressure mode is what the Jacobi iteration is slow on and what conjugate gradients converge on
// first. Measured (a 6 x 24 x 6 column at a 4 ms step, tolerance 5e-5, 1 and 2 threads):
// conjugate gradients 118 corrections, the Jacobi iteration 565 or 232, the same pressure at the
// base (8785 and 8788 Pa). The Jacobi count depends on the last bits of the sums: the same
// column took 565 or 232 corrections when the solver's passes added their lanes in another order,
// and the two counts also came from two call sites of the same test code (with 150 corrections
// its error was 2.34 or 1.53 times the tolerance), so the test compares the two methods within a
// budget of 150 corrections rather than by the Jacobi iteration's count.
// Conjugate gradients from the first correction on took 195. A free cluster squeezed from all
// sides is the other case: there the particles at its surface leave and join the compressed set,
// and conjugate gradients alone took 55 corrections against Jacobi's 36 (14^3 particles at 1/s,
// tolerance 1e-4), which is why the first corrections are Jacobi's.
TEST(Dfsph, ConjugateGradientsNeedFewerCorrectionsThanJacobiOnADeepColumn) {
  const double dt = 0.004, tol = 5e-5;
  const auto solve = [&](SolveMethod method, int budget) {
    Column c(6, 24, float(dt));
    StageContext ctx = c.ctx();
    const SolveResult r = density_solve(ctx, c.df, dt, tol, budget, false, method);
    // The pressure the solve found at the column's base (both methods solve one system).
    double base = 0;
    int count = 0;
    for (std::size_t i = 0; i < c.ps.size(); ++i)
      if (c.ps.position[i].y() < -c.box.half_size.y() + c.kernels.cubic.h / 2) {
        base += c.ps.pressure[i];
        ++count;
      }
    return std::pair{r, base / count};
  };
  constexpr int kBudget = 150;
  const auto [jacobi, p_jacobi] = solve(SolveMethod::jacobi, kBudget);
  const auto [cg, p_cg] = solve(SolveMethod::conjugate_gradients, kBudget);
  const auto [jacobi_full, p_jacobi_full] = solve(SolveMethod::jacobi, 1000);
  std::printf(
      "within %d corrections: Jacobi error %.2f tol, conjugate gradients %.2f tol after %d; "
      "Jacobi to the tolerance: %d; base pressure %.1f and %.1f Pa\n",
      kBudget, jacobi.error / tol, cg.error / tol, cg.iterations, jacobi_full.iterations,
      p_jacobi_full, p_cg);
  EXPECT_FALSE(cg.capped);
  EXPECT_LE(cg.error, tol);
  EXPECT_TRUE(jacobi.capped);
  EXPECT_GT(jacobi.error, 1.3 * tol);
  EXPECT_FALSE(jacobi_full.capped);
  EXPECT_LE(jacobi_full.error, tol);
  EXPECT_GT(jacobi_full.iterations, cg.iterations);
  EXPECT_NEAR(p_cg, p_jacobi_full, 0.1 * p_jacobi_full);
}

TEST(Dfsph, BadSolverSettingsAreRefused) {
  double v = -1;
  auto err = parse_parameter("solver", "foo", v);
  ASSERT_TRUE(err.has_value());
  EXPECT_NE(err->find("mueller2003"), std::string::npos) << *err;
  EXPECT_NE(err->find("dfsph"), std::string::npos) << *err;
  EXPECT_FALSE(parse_parameter("solver", "dfsph", v).has_value());
  EXPECT_EQ(v, double(Solver::dfsph));
  EXPECT_FALSE(parse_parameter("solver", "mueller2003", v).has_value());
  EXPECT_EQ(v, double(Solver::mueller2003));
  EXPECT_TRUE(check_parameter("solver", 2).has_value());
  EXPECT_TRUE(check_parameter("solver", 0.5).has_value());
  EXPECT_TRUE(check_parameter("dfsph_density_tolerance", 0).has_value());
  EXPECT_TRUE(check_parameter("dfsph_density_tolerance", std::numeric_limits<double>::quiet_NaN())
                  .has_value());
  EXPECT_TRUE(check_parameter("dfsph_divergence_tolerance", 0).has_value());
  EXPECT_TRUE(check_parameter("dfsph_max_iterations", 0).has_value());
  EXPECT_TRUE(check_parameter("dfsph_max_iterations", 2.5).has_value());
  EXPECT_TRUE(check_parameter("wall_slip", 1.5).has_value());
  EXPECT_FALSE(check_parameter("dfsph_max_iterations", 50).has_value());
  EXPECT_EQ(choice_name("solver", 1), "dfsph");
}

}  // namespace
}  // namespace sph

namespace sph {
namespace {

// A column at rest under DFSPH (Bender & Koschier 2017) in a closed box: it must stay at rest
// (no creeping speed), its density at the solver's tolerance, and its pressure hydrostatic,
// p = rho0 g (H - y), on average over the last 0.2 s (a single step's pressure carries the solve's
// residual, which at the tolerance is a smooth mode: docs/design.md, "DFSPH").
// Water H deep on the floor of a closed box w wide and `height` high, under DFSPH.
SceneDesc column_at_rest(float w, float height, float H, int particles) {
  SceneDesc scene = default_scene();
  scene.box_size = {w, height, w};
  const float floor = -0.5f * height;
  scene.blocks = {FluidBlock{{-w / 2, floor, -w / 2}, {w / 2, floor + H, w / 2}, {0, 0, 0}}};
  scene.params.particle_count = particles;
  scene.params.surface_tension = 0;
  scene.params.rotation_speed = 0;
  scene.params.solver = double(Solver::dfsph);
  return scene;
}

TEST(DfsphScene, ColumnAtRestIsHydrostaticAndStill) {
  SceneDesc scene = column_at_rest(0.2f, 0.6f, 0.3f, 3000);
  Simulation sim(scene);
  const Particles& ps = sim.particles();
  const double g = scene.params.gravity, rho0 = scene.params.rest_density;
  const double floor = -0.3, H = 0.3;
  double scale_sum = 0, worst_rms = 0, worst_density = 0;
  int samples = 0;
  while (sim.time() < 0.6) {
    const StepStats& s = sim.step();
    ASSERT_EQ(s.particles_outside, 0);
    if (sim.time() < 0.4) continue;
    double v2 = 0, pn = 0, pd = 0;
    for (std::size_t i = 0; i < ps.size(); ++i) {
      v2 += ps.velocity[i].squaredNorm();
      worst_density = std::max(worst_density, double(ps.density[i]) / rho0 - 1);
      const double depth = H - (ps.position[i].y() - floor);
      if (depth < 0.3 * H) continue;  // the solve's pressure near the free surface is noise
      const double hydro = rho0 * g * depth;
      pn += ps.pressure[i] * hydro;
      pd += hydro * hydro;
    }
    worst_rms = std::max(worst_rms, std::sqrt(v2 / double(ps.size())));
    scale_sum += pn / pd;
    ++samples;
  }
  ASSERT_GT(samples, 10);
  // Measured (3211 particles; the initial positions moved by up to 4 float ulps, seeds 0-5, as
  // sph-report's --perturb; 1 and 2 threads): the largest RMS speed over 0.4-0.6 s 0.0115-0.0119
  // m/s, under the 0.01 sqrt(gH) = 0.0172 m/s; with the iteration cap at 100 instead of
  // the default 200 it was 0.016-0.023 (the cap stopped some solves, and what they left kept the
  // column moving). Density at most 0.08-0.29% above rho0, mean pressure scale 0.976-0.984.
  EXPECT_LT(worst_rms, 0.01 * std::sqrt(g * H));
  EXPECT_LT(worst_density, 0.005);
  EXPECT_NEAR(scale_sum / samples, 1.0, 0.08);
}

// The report's still column (sph-report's still water at 4000: 0.1 x 0.2 x 0.1 m of water, 4394
// particles, d = 7.7 mm) at the default 4 ms step. Without the deep-water step limit
// (simulation.cpp, 0.45 d / sqrt(g H): 2 ms sub-steps here) the particles at depth jitter: this
// test then read a largest RMS speed of 0.059 m/s over 0.4-0.6 s, a largest speed of 0.255 m/s
// and a particle 6.2% compressed (the full sweep of 72261a2: 0.25 m/s and 16.6% over its run;
// docs/performance.md, "DFSPH: deep water at rest"). With it, over four starts moved by up to 4
// ulps: RMS at most 0.0150-0.0153 m/s (0.0107-0.0109 sqrt(gH); the figure is 0.01), the
// largest speed 0.0214-0.0218 m/s.
TEST(DfsphScene, DeepColumnAtTheDefaultStepStaysStill) {
  const SceneDesc scene = column_at_rest(0.1f, 0.3f, 0.2f, 4000);
  Simulation sim(scene);
  const Particles& ps = sim.particles();
  ASSERT_GT(ps.size(), 4000u);
  const double g = scene.params.gravity, H = 0.2;
  double worst_rms = 0, fastest = 0, worst_density = 0;
  while (sim.time() < 0.6) {
    const StepStats& s = sim.step();
    ASSERT_EQ(s.particles_outside, 0);
    if (sim.time() < 0.4) continue;
    double v2 = 0;
    for (std::size_t i = 0; i < ps.size(); ++i) {
      v2 += ps.velocity[i].squaredNorm();
      fastest = std::max(fastest, double(ps.velocity[i].norm()));
    }
    worst_rms = std::max(worst_rms, std::sqrt(v2 / double(ps.size())));
    worst_density = std::max(worst_density, s.density_error_max);
  }
  std::printf(
      "deep column: largest RMS speed %.4f m/s (%.4f sqrt(gH)), largest %.4f m/s, "
      "density at most %.4f above rho0\n",
      worst_rms, worst_rms / std::sqrt(g * H), fastest, worst_density);
  EXPECT_LT(worst_rms, 0.02 * std::sqrt(g * H));
  EXPECT_LT(fastest, 0.05);
  EXPECT_LT(worst_density, 0.005);
}

// deepest_water, which sets that limit: a lattice column's depth exactly, spray above a pool and
// a thin sheet up a wall not counted as depth.
TEST(DeepestWater, ReadsALatticeColumnsDepthAndIgnoresSprayAndSheets) {
  const float d = 0.01f, V = d * d * d;
  Particles ps;
  const auto add = [&](float x, float y, float z) {
    ps.resize(ps.size() + 1);
    ps.position.back() = {x, y, z};
  };
  // A pool 10 x 10 spacings wide and 5 deep, and a column 4 x 4 wide and 30 deep beside it.
  for (int i = 0; i < 10; ++i)
    for (int k = 0; k < 10; ++k)
      for (int j = 0; j < 5; ++j) add(d * float(i), d * float(j), d * float(k));
  EXPECT_NEAR(deepest_water(ps, d, d, V), 5 * d, 1e-6);
  // Spray: a sparse cloud high above the pool, one particle in 27 cells' worth of space.
  for (int i = 0; i < 10; i += 3)
    for (int k = 0; k < 10; k += 3)
      for (int j = 20; j < 60; j += 3) add(d * float(i), d * float(j), d * float(k));
  EXPECT_LT(deepest_water(ps, d, d, V), 7 * d);
  // A sheet one spacing thick up the wall x = -d, 50 spacings high: the window three bins wide
  // holds at most the sheet, two columns of the pool and a column of the spray,
  // (50 + 2 x 5 + 14 / 3) / 3 = 21.6 spacings.
  for (int k = 0; k < 10; ++k)
    for (int j = 0; j < 50; ++j) add(-d, d * float(j), d * float(k));
  EXPECT_LT(deepest_water(ps, d, d, V), 21.6 * d + 1e-6);
  // The deep column: its depth, whichever way the lattice is offset against the bins.
  for (float offset : {0.0f, 0.3f * d, 0.5f * d, 0.77f * d, 0.99f * d}) {
    Particles col = ps;
    for (int i = 0; i < 4; ++i)
      for (int k = 0; k < 4; ++k)
        for (int j = 0; j < 30; ++j) {
          col.resize(col.size() + 1);
          col.position.back() = {0.5f + offset + d * float(i), d * float(j), d * float(k)};
        }
    EXPECT_NEAR(deepest_water(col, d, d, V), 30 * d, 1e-5) << offset;
  }
  // A particle gone non-finite is left out (the integrator's guard deals with it).
  const double before = deepest_water(ps, d, d, V);
  add(std::numeric_limits<float>::quiet_NaN(), 0, 0);
  EXPECT_DOUBLE_EQ(deepest_water(ps, d, d, V), before);
  // Two particles a kilometre apart: no grid of 10^5 bins, their height plus two bins instead.
  Particles far;
  far.resize(2);
  far.position[0] = {0, 0, 0};
  far.position[1] = {1000, 0.5f, 0};
  EXPECT_NEAR(deepest_water(far, d, d, V), 0.5 + 2 * d, 1e-6);
}

}  // namespace
}  // namespace sph
