// Solid bodies in the water (sph/scene.h: BodyDesc) as the SPH sums see them: dummy boundary
// particles after Adami, Hu & Adams 2012, "A generalized wall boundary condition for smoothed
// particle hydrodynamics" (J. Comput. Phys. 231), docs/design.md "Solid bodies".
//
// Each body is filled, in its own frame, on a lattice of the fluid's spacings, to a depth of the
// kernel support below its surface: the lattice points whose cell centre is inside. For a body
// the box does not rotate, the lattice is the fluid's own (fluid_fill.h), so the fluid and the
// body share one lattice and a fluid particle beside a face sees a full neighbourhood, as inside
// the fluid. Every sub-step the boundary particles join the wall ghosts (wall_ghosts.h) on the
// fluid's grid, with the body's velocity (omega x r: a static body turns with the box), and take
// part in every pair sum with the fluid particle mass m:
//   - density (both solvers): rho_i += m W(x_i - x_b), as a fluid neighbour would;
//   - Müller's solver: each boundary particle's pressure extrapolated from the fluid around it
//     (Adami et al. 2012, eq. 27):
//       p_b = (sum_f p_f W_bf + (g - a_b) . sum_f rho_f (x_b - x_f) W_bf) / sum_f W_bf,
//     a_b = omega x (omega x x_b) the body's acceleration in the turning box, and its density
//     from the equation of state, rho_b = rho0 + p_b / k; the pressure pair term is then the
//     fluid's own, -m (p_i + p_b) / (rho_i rho_b) grad W_ib;
//   - DFSPH (Bender & Koschier 2017): the boundary particle has no stiffness of its own (q_b = 0
//     in the velocity corrections, as the boundary samples of Akinci et al. 2012 in Bender &
//     Koschier's solver), and its velocity is the body's in D rho / Dt.
// A position projection after the wall collision is the safety net beside the pressure: a fluid
// particle inside a body is put back on its surface (plus the container's margin) and its normal
// velocity relative to the body reflected with the walls' restitution; the events are counted.
// A scene without bodies has no Bodies::active() and runs none of this.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <span>
#include <vector>

#include "container.h"
#include "dfsph_solver.h"
#include "sph/scene.h"
#include "sph/simulation.h"
#include "stages.h"

namespace sph {

// One body's shape in its own frame, scale applied: signed distance (negative inside), m.
class BodyGeometry {
 public:
  // step: the mesh's distance grid spacing (ignored for the primitives).
  BodyGeometry(const BodyDesc& body, float step);
  float distance(const Eigen::Vector3f& p) const;
  // The outward unit normal at p (the distance's gradient by central differences).
  Eigen::Vector3f normal(const Eigen::Vector3f& p) const;
  // Half extents of an axis-aligned box around the shape, m.
  Eigen::Vector3f bound() const { return bound_; }

 private:
  BodyShape shape_;
  Eigen::Vector3f half_{0, 0, 0}, bound_{0, 0, 0};
  float radius_ = 0, half_length_ = 0, step_ = 0;
  // Mesh: the exact signed distance on a grid (trilinear between its points); beyond the grid,
  // the distance to the grid box plus the value at its nearest point.
  Eigen::Vector3f origin_{0, 0, 0};
  Eigen::Vector3i dims_{0, 0, 0};
  std::vector<float> grid_;
};

// The exact signed distance to a closed, outward-wound mesh: the distance to the nearest
// triangle, negative where the generalised winding number (the solid angle the triangles
// subtend, over 4 pi; Jacobson, Kavan & Sorkine-Hornung 2013) exceeds 1/2.
float mesh_signed_distance(const TriangleMesh& mesh, float scale, const Eigen::Vector3f& p);

// The shape's corners or extreme points in the box frame (at angle 0), for the inside-the-box
// check of validate_scene.
std::vector<Eigen::Vector3f> body_extreme_points(const BodyDesc& body);

class Bodies {
 public:
  // Samples every body of the scene on the fluid lattice's spacings `cell` to depth h.
  void build(const SceneDesc& scene, const Eigen::Vector3f& cell, float h);
  bool active() const { return !geometry_.empty(); }
  std::size_t particle_count() const { return local_.size(); }
  std::size_t body_count() const { return geometry_.size(); }
  // The boundary particles of body b in the box frame (for tests and pictures).
  std::vector<Eigen::Vector3f> boundary_particles(std::size_t b) const;
  float sampling_depth() const { return depth_; }

  // Removes the initial fluid points closer to a body than `clearance` (0 for a body on the
  // fluid's lattice; the lattice partition then gives each cell to one of them).
  void remove_fluid_inside(std::vector<Eigen::Vector3f>& position,
                           std::vector<Eigen::Vector3f>& velocity, float spacing) const;

  // Poses the boundary particles in the world for this sub-step's box and lists those within h
  // of the fluid's bounding box; WallGhosts::build takes them from positions()/velocities().
  void place(const Container& box, const Particles& fluid, float h);
  std::span<const Eigen::Vector3f> positions() const { return world_; }
  std::span<const Eigen::Vector3f> velocities() const { return world_velocity_; }

  // After the density stage. Müller's solver: every boundary entry of ctx.ghosts takes the
  // extrapolated pressure above (1/rho_b and p_b/rho_b), and the pressure force the fluid puts
  // on each body is summed (forces()). DFSPH: 1/rho0 and no pressure (the solves carry it).
  void mueller_boundary(StageContext& ctx);
  void dfsph_boundary(StageContext& ctx);
  // After DFSPH's density solve: the force of both solves' pressures on each body,
  // sum_i m (kappa_i + kappa^v_i) sum_b m grad W_ib over the sub-step's pairs.
  void dfsph_forces(StageContext& ctx, const DfsphFields& df);
  // The last sub-step's pressure force on each body and its torque about the body's position,
  // world frame, N and N m.
  const std::vector<BodyForce>& forces() const { return forces_; }

  struct Contact {
    int corrected = 0;  // fluid particles put back out of a body
    float deepest = 0;  // how far inside the deepest was, m
  };
  // The safety net after the walls' collision (see above).
  Contact enforce(const Container& box, Particles& particles) const;
  // Fluid particles inside a body (must be 0 after every step).
  int count_inside(const Container& box, const Particles& particles) const;

 private:
  struct Pose {
    Eigen::Matrix3f rotation;  // box frame from body frame
    Eigen::Vector3f position;  // box frame
  };
  std::vector<BodyGeometry> geometry_;
  std::vector<Pose> pose_;
  std::vector<Eigen::Vector3f> local_;  // boundary particles, body frame
  std::vector<std::uint32_t> body_of_;  // per boundary particle
  std::vector<float> compression_;      // per boundary particle: rho_b / rho0 - 1, last
                                        // sub-step (Müller's solver)
  std::vector<Eigen::Vector3f> world_, world_velocity_;
  std::vector<std::uint32_t> placed_;  // boundary particle of each entry of world_
  std::vector<BodyForce> forces_;
  Eigen::Vector3f omega_{0, 0, 0};
  Eigen::Matrix3f world_from_box_ = Eigen::Matrix3f::Identity();
  float depth_ = 0;
  void add_force(std::uint32_t entry, const Eigen::Vector3f& f);
};

}  // namespace sph
