// The container walls as seen by the SPH sums: mirror ghosts. Without them a particle near a wall
// misses part of its kernel support: its density comes out 30-40% low, its pressure is clamped
// to zero, and the fluid is squeezed into the wall plane, where the collision's position clamp
// pumps energy into it (a column at rest explodes within a second). Every particle within h of
// a wall gets a mirror image behind it (behind two or three walls near an edge or a corner: one
// image per non-empty subset of the near walls), with its density and pressure and its velocity
// mirrored relative to the wall: the normal component reversed, the tangential one scaled by
// 2 wall_slip - 1 (1: kept, free slip; 0: reversed, no slip: the velocity then interpolates to
// zero at the wall, and the viscosity term drags the fluid along the wall as a no-slip wall does;
// the same image construction as Morris, Fox & Zhu 1997 for a flat wall). The fluid plus its images
// is a symmetric fluid, so the walls add no force the fluid itself would not make (Libersky et al.
// 1993; Colagrossi & Landrini 2003 use the same mirrored ghosts), and a fluid at rest on the
// lattice with d/2 between its outer layer and the walls sees exactly the neighbours an interior
// particle sees.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "candidates.h"
#include "container.h"
#include "neighbour_grid.h"
#include "sph/particles.h"

namespace sph {

struct WallGhosts {
  // A source with this bit set is a solid body's boundary particle (bodies.h), entry
  // source & ~kBodyEntry of body_positions: it has no fluid source, keeps the body's velocity
  // and takes its density and pressure from Bodies, not from copy_from_sources.
  static constexpr std::uint32_t kBodyEntry = 1u << 31;
  std::vector<std::uint32_t> source;      // the real particle each ghost mirrors
  std::vector<std::uint8_t> flips;        // bit a set: mirrored across a wall normal to box axis a
  std::vector<std::uint32_t> cell_start;  // on the fluid's grid: cell_count() + 1 offsets
  FluidFields fields;                     // ghost attributes in cell order
  std::size_t size() const { return source.size(); }
  // Set by the caller before build when the scene has bodies (bodies.h: Bodies::place); empty:
  // none, and nothing is added.
  std::span<const Eigen::Vector3f> body_positions, body_velocities;
  // Each body entry's mass in fluid particle masses (Bodies::masses; a mirror image has its
  // source's mass, the fluid's): DFSPH's pair sums take it (dfsph_solver.h: SolveRecord).
  std::span<const float> body_masses;
  // DFSPH with bodies (bodies.h: Bodies::dfsph_boundary): a body entry k's stiffness is the
  // Shepard average of its fluid neighbours', sum over [body_start[k], body_start[k + 1]) of
  // body_weight times the q of fluid particle body_fluid. Empty: no bodies.
  std::vector<std::uint32_t> body_start, body_fluid;
  std::vector<float> body_weight;
  // Per ghost: a body entry's hydrostatic part of its stiffness, (g - a_b) . sum_j W_bj (x_b -
  // x_j) / (rho0 sum_j W_bj) (Adami et al. 2012, eq. 27, over rho0^2), which the density solve
  // adds once a sub-step (dfsph_solver.h); 0 for a mirror ghost. Empty: no bodies.
  std::vector<float> body_hydrostatic;

  // Builds the images of particles (in grid order) within h of a wall and bins them on grid.
  // Fills positions and velocities; density and pressure follow with copy_from_sources.
  // slip: the tangential factor's wall_slip (see above).
  void build(const Particles& particles, const Container& box, float h, const NeighbourGrid& grid,
             float slip);
  // Recomputes every ghost's velocity from its source's in fluid.vx/vy/vz (and position in
  // fluid.x/y/z), with the given slip: the pressure solves of DFSPH take the free-slip images
  // (slip 1) as their velocity constraint, viscosity the wall's slip.
  void refresh_velocities(const FluidFields& fluid, const Container& box, float slip);
  // After the density stage: every ghost takes its source's 1/rho and p/rho.
  void copy_from_sources(const FluidFields& fluid);

 private:
  struct Draft {  // a ghost before the sort by cell
    Eigen::Vector3f position, velocity;
    std::uint32_t source, cell;
    std::uint8_t flips;
  };
  std::vector<std::vector<Draft>> drafts_;    // per thread
  std::vector<std::uint32_t> thread_counts_;  // threads x cells, for the parallel scatter
};

}  // namespace sph
