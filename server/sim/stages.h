// The pair-loop stages of one sub-step (Müller, Charypar & Gross 2003). Each reads and writes the
// particle arrays through a StageContext; the solver (simulation.cpp) chains them.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "candidates.h"
#include "container.h"
#include "kernels.h"
#include "neighbour_grid.h"
#include "neighbour_list.h"
#include "sph/parameters.h"
#include "sph/particles.h"
#include "wall_ghosts.h"

namespace sph {

// The colour field's per-particle values, in grid order (surface_tension_stage.cpp).
struct SurfaceFields {
  std::vector<float> nx, ny, nz;  // n_hat, the unit colour gradient (zero off the surface layer)
  std::vector<float> length;      // |n| = |grad c|, 1/m
  std::vector<float> layer;       // s in [0, 1]: how much the particle is in the surface layer
  std::vector<float> kappa;       // curvature estimate, 1/m
  void resize(std::size_t n) {
    for (auto* v : {&nx, &ny, &nz, &length, &layer, &kappa}) v->resize(n);
  }
};

struct StageContext {
  Particles& particles;
  FluidFields& fields;
  NeighbourGrid& grid;
  std::vector<CandidateBuffer>& buffers;        // one per OpenMP thread
  std::vector<std::uint32_t>& order;            // scratch for the sort permutation
  std::vector<Eigen::Vector3f>& surface_accel;  // colour-field output, m/s^2
  const Kernels& kernels;
  float mass;  // kg per particle
  const Parameters& params;
  const Container& box;
  WallGhosts& ghosts;
  SurfaceFields& surface;
  float surface_weight;        // weight for the missing gas side (surface_calibration.h)
  float surface_layer_length;  // |n| h of a flat face's outer layer (surface_calibration.h)
  // Where compute_density puts the sub-step's neighbour lists (neighbour_list.h), which
  // compute_forces reads; null in set-ups that run no force pass (none are built then).
  NeighbourList* neighbours = nullptr;
  std::vector<PairRecord>* records = nullptr;  // compute_forces' packed neighbour attributes
  Particles* reorder_scratch = nullptr;        // sort_by_cell's storage for Particles::reorder
};

// Neighbours: sort the particles by cell (Particles::reorder), fill fields.x/y/z and build the
// wall ghosts (wall_ghosts.h).
void sort_by_cell(StageContext& ctx);

// rho_i = m sum_j W(r_ij) (kernels.h: DensityKernel, poly6 with a cusp inside h/sqrt(5)) (self and
// wall ghosts included); p_i = k (rho_i - rho0), clamped to p >= 0 when clamp_negative_pressure is
// on. Fills inv_density and pressure_density for the later gathers, and ctx.neighbours (when set)
// with every particle's neighbours within h.
void compute_density(StageContext& ctx);

// Only the neighbour lists of compute_density, into ctx.neighbours (which must be set): for a
// sub-step whose density came from elsewhere (DFSPH's cubic spline) before compute_forces.
void build_neighbour_lists(StageContext& ctx);

// Continuum surface force on the colour field c = sum_j (m/rho0) W_poly6: n = grad c; in the
// outermost layer (|n| h between 0.3 and 0.8 of a flat face's, ramped; and |n| >
// surface_threshold) kappa = -div(n/|n|), and f = w sigma kappa n with w = surface_weight.
// Stores a = f/rho_i in surface_accel.
// Müller et al. 2003 use -sigma lap(c) n/|n| instead; in a one-phase fluid lap(c) changes sign
// inside the surface layer, so that force pushes the outermost particles outwards and a small drop
// boils (the l = 2 droplet of sph-report: kinetic energy 580-2200 times its mode's).
void compute_surface_tension(StageContext& ctx);

// a_i = (f_pressure + f_viscosity + f_surface)/rho_i + g, with
//   f_pressure  = -sum_j m (p_i + p_j)/rho_j grad W(r_ij), W the density kernel (force_stage.cpp)
//   f_viscosity =  mu sum_j m (v_j - v_i)/rho_j lap W_visc(r_ij)       (only when with_viscosity)
// with the wall ghosts among the j, over the neighbour lists of ctx.neighbours (compute_density's,
// or made here by build_neighbour_lists when they are not current).
// Both pair terms are antisymmetric once divided by rho_i, so sum_i m a_i = 0 without gravity.
// Without with_pressure the pressure term is left out (DFSPH's non-pressure accelerations: its
// solves carry the pressure).
void compute_forces(StageContext& ctx, bool with_viscosity, bool with_surface_tension,
                    bool with_pressure = true);

}  // namespace sph
