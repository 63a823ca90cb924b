// Each physical term of the solver against a known answer, through Simulation::step (the stage
// code that runs, not the kernels' scalar helpers): viscosity on a shear wave, the pressure force
// and density on a close pair (inside and outside the core r* = h/sqrt(5)), gravity on a free
// particle, the wall's restitution, and the core's repulsion on squeezed particles. Each fails
// when its coefficient is off by 20%.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <numbers>

#include "kernels.h"
#include "sph/simulation.h"

namespace sph {
namespace {

// A box filled with fluid on the lattice (d = 0.02 m, h = 2d), no gravity, no surface tension,
// one tiny fixed step so that the accelerations read after step() are those of the state set.
SceneDesc full_box() {
  SceneDesc s = default_scene();
  s.name = "shear";
  s.box_size = {0.2f, 0.8f, 0.2f};
  s.blocks = {FluidBlock{{-0.1f, -0.4f, -0.1f}, {0.1f, 0.4f, 0.1f}, {0, 0, 0}}};
  s.params.particle_count = 4000;  // 10 x 40 x 10
  s.params.gravity = 0;
  s.params.surface_tension = 0;
  s.params.time_step = 1e-5;  // the smallest allowed
  s.params.adaptive_time_step = 0;
  return s;
}

// Viscous acceleration of v_x = U sin(k y), the shear wave whose decay rate is nu k^2:
// a_x = (mu/rho0) d2v_x/dy2 = -nu k^2 U sin(k y). Müller et al.'s (2003) viscosity kernel,
// lap W_visc = 45/(pi h^6) (h - r), has integral r^2 lap W_visc dV = 6, so the SPH sum
// mu sum_j (m/rho_j) (v_j - v_i) lap W_visc tends to this Laplacian as k h -> 0 and d/h -> 0.
struct ShearResult {
  double ratio;     // fitted a_x / (-nu k^2 U sin(k y)) over the interior
  double residual;  // RMS of a_x - fit, over nu k^2 U
};
ShearResult shear_wave(double mu) {
  SceneDesc s = full_box();
  s.params.viscosity = mu;
  Simulation sim(s);
  const double U = 1, L = 0.8, k = 2 * std::numbers::pi / L;
  Particles& p = sim.particles_mutable();
  for (std::size_t i = 0; i < p.size(); ++i)
    p.velocity[i] = {float(U * std::sin(k * p.position[i].y())), 0, 0};
  sim.step();
  const double h = sim.support_radius(), nu_k2 = 1e-3 * k * k;  // per unit mu: (mu/rho0) k^2
  double num = 0, den = 0;
  std::vector<std::pair<double, double>> samples;  // (expected shape, a_x)
  for (std::size_t i = 0; i < sim.particles().size(); ++i) {
    const Eigen::Vector3f x = sim.particles().position[i];
    // More than h from every wall: the free-slip mirror ghosts do not reach.
    if (std::abs(x.x()) > 0.1 - h || std::abs(x.z()) > 0.1 - h || std::abs(x.y()) > 0.4 - h)
      continue;
    const double shape = -nu_k2 * U * std::sin(k * x.y());
    const double a = sim.particles().accel[i].x();
    samples.emplace_back(shape, a);
    num += shape * a;
    den += shape * shape;
  }
  EXPECT_GT(samples.size(), 500u);
  const double fit = num / den;  // a_x = fit * mu * shape
  double r2 = 0;
  for (const auto& [shape, a] : samples) r2 += (a - fit * shape) * (a - fit * shape);
  return {fit / (mu > 0 ? mu : 1), std::sqrt(r2 / samples.size()) / (nu_k2 * U * (mu > 0 ? mu : 1))};
}

// The same sum over the infinite lattice of spacing d = h/2, in double: the ratio of the SPH
// estimate to nu lap v for this wave (cos(k y_j) - 1 is the velocity difference over sin(k y_i),
// the odd sin part summing to zero by symmetry).
double lattice_shear_ratio(double h, double d, double k, double volume) {
  const int reach = int(std::ceil(h / d));
  double sum = 0;
  for (int a = -reach; a <= reach; ++a)
    for (int b = -reach; b <= reach; ++b)
      for (int c = -reach; c <= reach; ++c) {
        const double r = d * std::sqrt(double(a * a + b * b + c * c));
        if (r >= h) continue;
        sum += volume * (std::cos(k * b * d) - 1) * 45 / (std::numbers::pi * std::pow(h, 6)) * (h - r);
      }
  return sum / (-k * k);
}

TEST(Terms, ViscousAccelerationOfAShearWaveIsNuTimesItsLaplacian) {
  const ShearResult with = shear_wave(5.0);
  SceneDesc s = full_box();
  const Simulation probe(s);
  const double lattice =
      lattice_shear_ratio(probe.support_radius(), probe.spacing(), 2 * std::numbers::pi / 0.8,
                          probe.particle_mass() / 1000.0);
  std::printf("shear wave: a_x / (nu lap v_x) = %.4f (lattice sum %.4f), residual %.4f\n",
              with.ratio, lattice, with.residual);
  // The lattice at h = 2d and k h = 0.31 carries 0.93 of the continuum's Laplacian (measured
  // 0.926 by the stage); a coefficient 20% off gives 0.74 or 1.11.
  EXPECT_NEAR(with.ratio, lattice, 0.01 * lattice);
  EXPECT_GT(lattice, 0.85);
  EXPECT_LT(lattice, 1.05);
  EXPECT_LT(with.residual, 0.01);
  // Without viscosity nothing else accelerates a shear flow along x (the pressure is uniform).
  const ShearResult without = shear_wave(0.0);
  EXPECT_LT(std::abs(without.ratio), 0.01) << "a_x without viscosity, per unit of mu = 1";
}

// Two particles near the centre of a 1 m box, far from its walls.
Simulation pair_sim() {
  SceneDesc s = default_scene();
  s.blocks = {FluidBlock{{-0.01f, -0.01f, -0.01f}, {0.01f, 0.01f, 0.01f}, {0, 0, 0}}};
  s.params.particle_count = 2;
  s.params.gravity = 0;
  s.params.viscosity = 0;
  s.params.surface_tension = 0;
  s.params.clamp_negative_pressure = 0;  // a lone pair is below rho0: p < 0, they attract
  s.params.time_step = 1e-5;  // the smallest allowed
  s.params.adaptive_time_step = 0;
  Simulation sim(s);
  // The lattice may give a few more: park the others far apart and far from the pair and walls.
  Particles& p = sim.particles_mutable();
  for (std::size_t i = 2; i < p.size(); ++i) p.position[i] = {0.3f, 0.3f * (float(i) / 4 - 1), 0.3f};
  return sim;
}

TEST(Terms, PressureForceOnACloseParticlePairIsTheDensityKernelsGradient) {
  // a_i = -m (p_i + p_j) / (rho_i rho_j) grad W(r_ij), rho = m (W(0) + W(r)), p = k (rho - rho0),
  // with W and grad W from DensityKernel: inside r* (its constant-slope core, the stages' second
  // pass) and outside (the vector loop's poly6).
  for (double r_over_h : {0.05, 0.2, 0.3, 0.6, 0.9}) {
    Simulation sim = pair_sim();
    const float h = sim.support_radius();
    const Eigen::Vector3f dir = Eigen::Vector3f(1, 2, -0.5f).normalized();
    Particles& p = sim.particles_mutable();
    p.position[0] = Eigen::Vector3f(0.01f, -0.02f, 0.03f);
    p.position[1] = p.position[0] + float(r_over_h) * h * dir;
    p.velocity[0].setZero();
    p.velocity[1].setZero();
    const Eigen::Vector3f x0 = p.position[0], x1 = p.position[1];
    sim.step();  // sorts the particles by cell: find the pair again by position
    const Particles& q = sim.particles();
    auto nearest = [&](const Eigen::Vector3f& x) {
      std::size_t best = 0;
      for (std::size_t i = 1; i < q.size(); ++i)
        if ((q.position[i] - x).squaredNorm() < (q.position[best] - x).squaredNorm()) best = i;
      return best;
    };
    const std::size_t i0 = nearest(x0), i1 = nearest(x1);
    ASSERT_NE(i0, i1);
    const DensityKernel w(h);
    const double m = sim.particle_mass(), k = sim.parameters().stiffness;
    const Eigen::Vector3f r01 = x0 - x1;  // the state the step's forces saw
    const double rho = m * (double(w.value(0)) + w.value(r01.squaredNorm()));
    const double pr = k * (rho - sim.parameters().rest_density);
    const Eigen::Vector3d a0 = -m * 2 * pr / (rho * rho) * w.gradient(r01).cast<double>();
    EXPECT_NEAR(q.density[i0], rho, 1e-4 * rho) << r_over_h;
    EXPECT_NEAR(q.pressure[i0], pr, 1e-3 * std::abs(pr)) << r_over_h;
    EXPECT_LT((q.accel[i0].cast<double>() - a0).norm(), 1e-3 * a0.norm()) << r_over_h;
    EXPECT_LT((q.accel[i1].cast<double>() + a0).norm(), 1e-3 * a0.norm()) << r_over_h;
    ASSERT_GT(a0.norm(), 0) << r_over_h;
  }
}

// One particle of a 2 cm lattice cell (h = 4 cm) in the 1 m box.
SceneDesc one_particle() {
  SceneDesc s = default_scene();
  s.blocks = {FluidBlock{{-0.01f, -0.01f, -0.01f}, {0.01f, 0.01f, 0.01f}, {0, 0, 0}}};
  s.params.particle_count = 1;
  return s;
}

TEST(Terms, GravityAcceleratesAFreeParticleAtG) {
  SceneDesc s = one_particle();
  s.params.viscosity = 0;
  Simulation sim(s);
  Particles& p = sim.particles_mutable();
  p.position[0] = {0, 0.3f, 0};
  p.velocity[0].setZero();
  while (sim.time() < 0.2) sim.step();
  const double g = sim.parameters().gravity, t = sim.time();
  EXPECT_NEAR(sim.particles().velocity[0].y(), -g * t, 1e-4 * g * t);
  EXPECT_NEAR(sim.particles().position[0].y(), 0.3 - 0.5 * g * t * t, 0.02 * 0.5 * g * t * t);
}

TEST(Terms, AWallReflectsTheNormalVelocityWithTheRestitution) {
  // A lone particle (below rho0, so its ghost does not push) thrown at the +x wall leaves it at
  // -e v_n and keeps its tangential velocity (free slip).
  SceneDesc s = one_particle();
  s.params.gravity = 0;
  s.params.viscosity = 0;
  s.params.restitution = 0.3;
  Simulation sim(s);
  Particles& p = sim.particles_mutable();
  p.position[0] = {0.45f, 0, 0};
  p.velocity[0] = {2, 0.5f, 0};
  while (sim.time() < 0.1) sim.step();
  EXPECT_NEAR(sim.particles().velocity[0].x(), -0.3 * 2, 1e-3);
  EXPECT_NEAR(sim.particles().velocity[0].y(), 0.5, 1e-3);
  EXPECT_LT(sim.particles().position[0].x(), 0.5f);
}

TEST(Terms, NearlyCoincidentParticlesDoNotStick) {
  // A block at rest with ten pairs squeezed to 2% of h apart: the density kernel's core keeps a
  // constant push inside r*, so within one step every pair is pushed apart (poly6's own gradient
  // vanishes as r -> 0, so pairs that close would hardly feel each other).
  SceneDesc s = default_scene();
  s.box_size = {0.3f, 0.3f, 0.3f};
  s.blocks = {FluidBlock{{-0.15f, -0.15f, -0.15f}, {0.15f, 0.15f, 0.15f}, {0, 0, 0}}};
  s.params.particle_count = 1000;
  s.params.gravity = 0;
  s.params.surface_tension = 0;
  s.params.viscosity = 1e-3;  // water: the default 5 Pa s would damp the separation
  Simulation sim(s);
  const float h = sim.support_radius();
  Particles& p = sim.particles_mutable();
  std::vector<std::pair<std::size_t, std::size_t>> pairs;
  for (std::size_t i = 0; i + 1 < p.size(); i += 97) {
    p.position[i + 1] = p.position[i] + Eigen::Vector3f(0.02f * h, 0, 0);
    pairs.emplace_back(i, i + 1);
  }
  auto smallest = [&] {
    double d = 1e9;
    const auto& x = sim.particles().position;
    for (std::size_t i = 0; i < x.size(); ++i)
      for (std::size_t j = i + 1; j < x.size(); ++j) d = std::min(d, double((x[i] - x[j]).norm()));
    return d;
  };
  const double before = smallest();
  sim.step();  // one 4 ms step
  const double after = smallest();
  std::printf("smallest distance: %.3f h before, %.3f h after one step\n", before / h, after / h);
  EXPECT_LT(before, 0.021 * h);
  // Measured 0.18 h. (Later the stirred fluid brings other pairs that close in passing.)
  EXPECT_GT(after, 0.1 * h);
}

}  // namespace
}  // namespace sph
