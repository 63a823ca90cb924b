// DFSPH (Bender & Koschier 2017) on whole scenes: an inviscid flow gains no energy, a free blob
// keeps its momentum, no particle gets beyond the walls of the fastest rotating tank, and the
// wall collision reports how far it put a particle back.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>
#include <vector>

#include "sph/parameters.h"
#include "sph/simulation.h"

namespace sph {
namespace {

SceneDesc dfsph_scene(SceneDesc s) {
  s.params.solver = double(Solver::dfsph);
  return s;
}

// Kinetic plus gravitational energy. DFSPH keeps the density at rho0 (within its tolerance), so
// there is no elastic energy to count, unlike p = k (rho - rho0) (tests/sim/solver_test.cpp).
double total_energy(const Simulation& sim) {
  const Particles& p = sim.particles();
  const double g = sim.parameters().gravity;
  double e = 0;
  for (std::size_t i = 0; i < p.size(); ++i)
    e += 0.5 * double(p.velocity[i].squaredNorm()) + g * double(p.position[i].y());
  return e * sim.particle_mass();
}

TEST(DfsphScene, InviscidDamBreakGainsNoEnergy) {
  // A 1:2 column released in a closed box, no viscosity, no surface tension: the flow splashes
  // and sloshes, and nothing in the equations adds energy (the pressure solves only remove the
  // compressing and diverging velocity; the wall collision keeps restitution 0.3 of the normal
  // speed). E - E0 may only fall.
  SceneDesc s = dfsph_scene(default_scene());
  s.box_size = {0.4f, 0.4f, 0.1f};
  s.blocks = {FluidBlock{{-0.2f, -0.2f, -0.05f}, {-0.1f, 0.0f, 0.05f}, {0, 0, 0}}};
  s.params.particle_count = 2000;
  s.params.viscosity = 0;
  s.params.surface_tension = 0;
  Simulation sim(s);
  const double e0 = total_energy(sim);
  const double scale = sim.particle_mass() * double(sim.particles().size()) * 9.81 * 0.2;  // M g H
  double gain = -1e300, loss = 0;
  while (sim.time() < 1.0) {
    sim.step();
    const double de = total_energy(sim) - e0;
    gain = std::max(gain, de);
    loss = std::min(loss, de);
  }
  std::printf("largest energy gain / (M g H) = %.5f, largest loss %.4f, max speed %.3f m/s\n",
              gain / scale, loss / scale, sim.last_stats().max_speed);
  // Measured (2000 particles): the largest gain at most 0.0004 M g H, the loss 0.25-0.28 M g H
  // by 1 s.
  EXPECT_LT(gain, 0.002 * scale);
  EXPECT_LT(loss, -0.05 * scale) << "the column never fell: nothing was measured";
}

TEST(DfsphScene, FreeBlobKeepsItsMomentum) {
  SceneDesc s = dfsph_scene(default_scene());
  s.box_size = {4, 4, 4};  // walls far from the fluid: no wall ghosts reach it
  s.blocks = {FluidBlock{{-0.2f, -0.2f, -0.2f}, {0.2f, 0.2f, 0.2f}, {0, 0, 0}}};
  s.params.particle_count = 3000;
  s.params.gravity = 0;
  s.params.surface_tension = 0;
  s.params.viscosity = 1;
  s.params.time_step = 1e-3;
  Simulation sim(s);
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> u(-1, 1);
  Particles& p = sim.particles_mutable();
  // Jittered positions (some pairs compressed, so the density solve acts) and random velocities
  // of 1 m/s (the divergence solve acts), with a net drift. A jitter of 0.1 d: at 0.2 d the
  // density solve stops at its cap with the compression growing (2.1 after 5 steps), at 0.3 d
  // the blob explodes (speeds of 9 km/s after 5 steps).
  for (std::size_t i = 0; i < p.size(); ++i) {
    p.position[i] += 0.1f * sim.spacing() * Eigen::Vector3f(u(rng), u(rng), u(rng));
    p.velocity[i] = Eigen::Vector3f(0.5f, 0, 0) + Eigen::Vector3f(u(rng), u(rng), u(rng));
  }
  auto momentum = [&] {
    Eigen::Vector3d m(0, 0, 0);
    for (const auto& v : sim.particles().velocity) m += v.cast<double>();
    return m;
  };
  auto speed_sum = [&] {
    double sum = 0;
    for (const auto& v : sim.particles().velocity) sum += v.norm();
    return sum;
  };
  const Eigen::Vector3d m0 = momentum();
  const double scale = speed_sum();
  double worst = 0;
  int iterations = 0;
  for (int k = 0; k < 20; ++k) {
    const StepStats& st = sim.step();
    iterations += st.density_iterations + st.divergence_iterations;
    worst = std::max(worst, (momentum() - m0).norm());
  }
  std::printf("momentum change / sum |v| = %.3g, solver iterations %d, sum |v| %.1f -> %.1f\n",
              worst / scale, iterations, scale, speed_sum());
  ASSERT_GT(iterations, 20) << "the solves did not act: nothing was tested";
  EXPECT_EQ(sim.last_stats().guard_events, 0u) << "sub-steps were rolled back";
  EXPECT_NEAR(sim.time(), 0.02, 1e-9);
  // Measured 7.7e-9 (float round-off of the pairwise corrections); one-sided corrections give
  // far more.
  EXPECT_LT(worst, 1e-6 * scale);
}

TEST(DfsphScene, NoParticleGetsBeyondTheWallsOfTheFastestRotatingTank) {
  SceneDesc s = dfsph_scene(default_scene());
  s.params.particle_count = 2000;
  s.params.rotation_speed = find_parameter("rotation_speed")->max;
  Simulation sim(s);
  // The collision keeps DFSPH's particles a quarter spacing inside each wall
  // (server/sim/simulation.cpp, container()): a particle it puts back by more than that was
  // beyond the wall before the clamp.
  const double margin = 0.25 * sim.spacing();
  double deepest = 0;
  const Eigen::Vector3f half = 0.5f * s.box_size;
  while (sim.time() < 2.0) {
    const StepStats& st = sim.step();
    ASSERT_EQ(st.particles_outside, 0) << "t = " << sim.time();
    deepest = std::max(deepest, st.wall_penetration_max);
    EXPECT_LE(st.wall_penetration_max, margin + 1e-3 * sim.spacing()) << "t = " << sim.time();
    const Eigen::Matrix3f box_from_world = sim.orientation().toRotationMatrix().transpose();
    for (const auto& x : sim.particles().position)
      ASSERT_TRUE(((box_from_world * x).array().abs() <= half.array()).all()) << sim.time();
  }
  std::printf("deepest put-back %.4f d (margin 0.25 d), max speed %.2f m/s\n",
              deepest / sim.spacing(), sim.last_stats().max_speed);
}

TEST(DfsphScene, TheWallCollisionReportsHowFarItPutAParticleBack) {
  // The rotating tank test above reads StepStats::wall_penetration_max; it must be measured under
  // DFSPH too. One particle at the collision's limit, a quarter spacing inside the +x wall,
  // moving out at 2 m/s: the CFL step moves it 0.4 d, beyond the wall, and the collision puts it
  // back.
  SceneDesc s = dfsph_scene(default_scene());
  s.blocks = {FluidBlock{{-0.01f, -0.01f, -0.01f}, {0.01f, 0.01f, 0.01f}, {0, 0, 0}}};
  s.params.particle_count = 1;
  s.params.gravity = 0;
  Simulation sim(s);
  const float d = sim.spacing();
  sim.particles_mutable().position[0] = {0.5f - 0.25f * d, 0, 0};
  sim.particles_mutable().velocity[0] = {2, 0, 0};
  const StepStats& st = sim.step();
  std::printf("put back %.3f d\n", st.wall_penetration_max / d);
  EXPECT_GT(st.wall_penetration_max, 0.1 * d);
  EXPECT_EQ(st.particles_outside, 0);
}

}  // namespace
}  // namespace sph
