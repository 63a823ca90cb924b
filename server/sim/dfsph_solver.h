// Divergence-free SPH (DFSPH) after Bender & Koschier 2015, "Divergence-Free Smoothed Particle
// Hydrodynamics" (SCA), and 2017, "Divergence-Free SPH for Incompressible and Viscous Fluids"
// (IEEE TVCG): the pressure solver selected by solver = dfsph. Two Jacobi-style solves act on the
// velocities, one making the velocity field divergence-free (D rho/Dt = 0), one making the density
// predicted after the position update the rest density; both take the stiffness of the last step
// as their first guess (warm start). The step then follows the flow's speed (CFL), not the speed
// of sound, which is what makes this solver fast (docs/design.md, "DFSPH").
//
// Walls: the mirror ghosts of wall_ghosts.h take part as if they were fluid, with their source's
// kappa and its velocity mirrored (free slip in the solves; the viscosity term sees the wall's
// slip). The fluid plus its images is then a symmetric fluid on which the solves act as on an
// unbounded one: no boundary particles are needed and the wall's pressure is the image's.
//
// Notation (2017 paper, Sect. 4): density and kernel gradients use the cubic spline
// (kernels.h: CubicSplineKernel), the kernel of the papers, so that the solves and the density
// agree; all fluid particles have the same mass m (calibrated to that kernel: fluid_fill.h), a
// body's boundary particles their own (bodies.h; DfsphFields::mass).
#pragma once

#include <array>

#include "stages.h"

namespace sph {

// What one solve did.
struct SolveResult {
  int iterations = 0;   // velocity corrections applied (the warm start not counted)
  double error = 0;     // the mean error reached (see the solves)
  bool capped = false;  // stopped by the iteration cap above the tolerance
};

// The pairs of one sub-step, built once with alpha from the sub-step's neighbour lists
// (neighbour_list.h) and used by every iteration of both solves (their passes then evaluate no
// kernel). Particle i's pairs are [start[i], start[i + 1]): its padded neighbour list as it is,
// kBlock entries at a time, with j in the lists' index space (fluid i, wall ghost k as
// fluid_count + k, the padding's dummy) and w_ij = m gradient_coef slope(r_ij^2), so that
// m grad W_ij = w_ij (x_i - x_j); w is zero for the particle itself and the padding. Whole blocks
// let the passes run without a remainder loop; a scalar a pair (8 bytes with j, against 16 with
// the gradient's three components) halves what each pass streams. A neighbour of another mass
// (a body's boundary particle) has it in w_ij: m_j grad W_ij = w_ij (x_i - x_j), so every pass
// over the pairs (alpha, D rho/Dt, the velocity corrections, the forces on bodies) takes it.
struct PairList {
  static constexpr std::uint32_t kBlock = NeighbourList::kPadding;
  std::vector<std::uint32_t> start, j;
  std::vector<float> w;
};

// What the solves' passes read of a neighbour j, one 32-byte record per index of the lists' index
// space: its position, this correction's q = kappa dt / rho (a ghost: its source's), its
// velocity (a ghost: its image's; the dummy far away, at rest, q = 0) and s = v . x, which lets
// the rate pass read one half of the record instead of both (dfsph_solver.cpp:
// density_rate_over). A neighbour's mass, m_j / m (1 but for a body's boundary particle:
// bodies.h), which the density sum and the pair list's w_ij take, is in DfsphFields::mass.
struct alignas(32) SolveRecord {
  float x = 0, y = 0, z = 0, q = 0;
  float vx = 0, vy = 0, vz = 0, s = 0;
};

// Per-particle scratch of the solves, in grid order (refilled every sub-step). The arrays over
// the lists' index space hold the fluid's n entries, then the ghosts', then the dummy's.
struct DfsphFields {
  PairList pairs;
  std::vector<float> alpha;          // alpha_i, eq. (11) of the 2015 paper
  std::vector<float> source;         // rho*_i - rho0 or D rho_i/Dt
  std::vector<std::uint8_t> sparse;  // 1: too few neighbours for the divergence solve
  // g_i = sum_j m grad W_ij (compute_alpha), which the rate pass takes: D rho_i/Dt =
  // v_i . g_i - x_i . sum_j w_ij v_j + sum_j w_ij s_j.
  std::vector<float> gx, gy, gz;
  // The velocity the records' velocities are taken relative to (the fluid's mean at the start of
  // a solve): the rate pass's sum does not change, its rounding does (dfsph_solver.cpp).
  std::array<float, 3> vref{};
  // Over the index space, only with bodies (else empty: every neighbour has the fluid's mass):
  // m_j / m.
  std::vector<float> mass;
  // Over the index space: this correction's q (copied into the records) and the records.
  std::vector<float> q;
  std::vector<SolveRecord> records;
  void resize(std::size_t n) {
    alpha.resize(n);
    source.resize(n);
    sparse.resize(n);
    gx.resize(n);
    gy.resize(n);
    gz.resize(n);
  }
};

// rho_i = sum_j m_j W_ij with the cubic spline (kernels.h: CubicSplineKernel), over fluid and
// ghosts; fills the particles' density and fields.inv_density (pressure_density 0: the solves
// carry the pressure), and the ghosts' copies. Sums over the sub-step's neighbour lists
// (ctx.neighbours, which must be set; built here when they are not current), which compute_alpha
// and the viscosity of compute_forces read after it: one candidate pass per sub-step.
void compute_density(StageContext& ctx, const CubicSplineKernel& w, DfsphFields& df);

// alpha_i = rho_i / (|sum_j m grad W_ij|^2 + sum_j |m grad W_ij|^2) (2015, eq. 11; the 2017
// paper's factor without the rho_i), over fluid and ghost neighbours; 0 where the denominator
// vanishes (a lone particle: no neighbour to push against). Builds the sub-step's PairList. Needs
// density and the lists (compute_density) and fills fields.vx/vy/vz from the particles' velocities
// and the ghosts' (free slip).
void compute_alpha(StageContext& ctx, DfsphFields& df);

// Divergence-free solve (2017, Algorithm 2 lines 11-15; eqs. 8-9): kappa^v_i = (1/dt) (D rho_i/Dt)
// alpha_i with D rho_i/Dt = sum_j m (v_i - v_j) . grad W_ij (0 for particles with too few
// neighbours: the free surface), the accumulated kappa kept >= 0 (dfsph_solver.cpp: a projected
// Jacobi iteration, relaxed); then
// v_i -= dt sum_j m (kappa^v_i/rho_i + kappa^v_j/rho_j) grad W_ij (eq. 9). Until the mean of
// (D rho/Dt) dt / rho0 is below tol. warm: start with the last solve's kappa (warm start, 2017
// Sect. 4.3). Works on fields.vx/vy/vz; the particles' velocities are updated at the end.
SolveResult divergence_solve(StageContext& ctx, DfsphFields& df, double dt, double tol,
                             int max_iterations, bool warm);

// Constant-density solve (2017, Algorithm 3; eqs. 12-14): rho*_i = rho_i + dt sum_j m (v*_i -
// v*_j) . grad W_ij (eq. 12), kappa_i = (rho*_i - rho0) alpha_i / dt^2, the accumulated kappa
// kept >= 0, the same velocity update, until the mean of max(rho* - rho0, 0)/rho0 is below tol.
// With bodies, their boundary particles' hydrostatic stiffness (wall_ghosts.h: body_hydrostatic)
// is applied first, once, as a correction of its own. Reads the predicted velocities from the
// particles and writes the corrected ones back. The particles' pressure is what both solves of
// the sub-step applied: p_i = (kappa_i + kappa^v_i) rho_i (both correct the velocities by the same
// pair term, eq. 9). In a deep column at a large step the divergence solve carries part of the
// weight: with the density solve's kappa alone, still water at 4225 particles and a 4 ms step
// showed 0.76 of the hydrostatic pressure, with both 0.99 (sph-report --parts validation --cases
// still_water --solvers dfsph --still-particles 4000).
// method: the papers' Jacobi iteration (the default), or four Jacobi corrections and then
// conjugate gradients (dfsph_solver.cpp: iterate_cg; measured, not the default: README, "A
// second pressure solver").
enum class SolveMethod { jacobi, conjugate_gradients };
SolveResult density_solve(StageContext& ctx, DfsphFields& df, double dt, double tol,
                          int max_iterations, bool warm, SolveMethod method = SolveMethod::jacobi);

}  // namespace sph
