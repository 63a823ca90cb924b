// Solid bodies in the water (sph/scene.h: BodyDesc) as the SPH sums see them: dummy boundary
// particles after Adami, Hu & Adams 2012, "A generalized wall boundary condition for smoothed
// particle hydrodynamics" (J. Comput. Phys. 231), docs/design.md "Solid bodies".
//
// Each body is filled, in its own frame, on a lattice of its own to a depth of the kernel support
// below its surface: the lattice points whose cell centre is inside (sample). A box's cells tile
// it exactly, about the fluid's spacings, its outer layer half a cell inside every face, so the
// boundary's mass ends at the true face wherever the fluid's lattice falls; a sphere or capsule
// in layers a spacing thick that follow its surface, each cut into pieces of about a cell with
// one particle at each piece's centroid (sample_layers); a mesh keeps the fluid's spacings,
// placed as the fluid's lattice lies when it is added, each cell its surface cuts kept for its
// part inside, at that part's centroid (sample). Each boundary
// particle weighs m_b = rho0 V_b, V_b its cell's (or piece's) volume and rho0 the
// fluid's calibrated rest density (m over the fluid's cell volume): a filled analogue of Akinci
// et al. 2012's psi = rho0 V_b ("Versatile rigid-fluid coupling for incompressible SPH"). Every
// sub-step the boundary particles join the wall ghosts (wall_ghosts.h) on the fluid's grid, with
// the body's velocity (omega x r: a static body turns with the box), and take part in every pair
// sum with their mass m_b (docs/design.md, "Solid bodies"; tests/sim: BoundaryMass.*,
// EffectiveFace.*):
//   - density (both solvers): rho_i += m_b W(x_i - x_b);
//   - Müller's solver: each boundary particle's pressure extrapolated from the fluid around it
//     (Adami et al. 2012, eq. 27):
//       p_b = (sum_f p_f W_bf + (g - a_b) . sum_f rho_f (x_b - x_f) W_bf) / sum_f W_bf,
//     a_b = omega x (omega x x_b) the body's acceleration in the turning box, and its density
//     from the equation of state, rho_b = rho0 + p_b / k; the pressure pair term is then the
//     fluid's own, the pair force -m m_b (p_i + p_b) / (rho_i rho_b) grad W_ib;
//   - DFSPH (Bender & Koschier 2017): the boundary particle has no stiffness of its own: its
//     stiffness is the Shepard average of the fluid's around it plus the extrapolation's
//     hydrostatic term over rho0^2 (dfsph_boundary), and its velocity is the body's in
//     D rho / Dt.
// A position projection after the wall collision is the safety net beside the pressure: a fluid
// particle inside a body is put back on its surface (plus the container's margin) and its normal
// velocity relative to the body reflected with the walls' restitution; the events are counted.
// One caught between two touching bodies, which would each put it into the other, is put at the
// nearest point outside all of them (Bodies::enforce).
// A scene without bodies has no Bodies::active() and runs none of this.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <span>
#include <string>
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

// What validate_scene checks of one body (sph/scene.h: BodyDesc), with its field named
// ("bodies[1].radius ..."); "" when it is fine. half: the box's half size.
std::string validate_body(const BodyDesc& body, const std::string& field,
                          const Eigen::Vector3f& half);

class Bodies {
 public:
  // Samples every body of the scene on its own lattice (about the fluid lattice's spacings
  // `cell`) to depth h; ids 1..n in the scene's order.
  void build(const SceneDesc& scene, const Eigen::Vector3f& cell, float h);
  bool active() const { return !bodies_.empty(); }
  std::size_t particle_count() const { return local_.size(); }
  std::size_t body_count() const { return bodies_.size(); }
  // The boundary particles of body b (in body order) in the box frame (for tests and pictures).
  std::vector<Eigen::Vector3f> boundary_particles(std::size_t b) const;
  // Their volumes V_b, m^3, in the same order: each weighs rho0 V_b in every pair sum, rho0 the
  // fluid's calibrated rest density m / (cell_x cell_y cell_z).
  std::vector<float> boundary_volumes(std::size_t b) const;
  float sampling_depth() const { return depth_; }

  // The bodies in body order (the order of forces()): the scene's, then those added, a removed
  // one leaving the order of the others as it was.
  std::vector<BodyState> states() const;
  // Body order of an id; throws std::invalid_argument naming it when there is none.
  std::size_t index_of(std::uint32_t id) const;
  // Checks the body (validate_body, and its velocities finite), samples it on its own lattice
  // and gives it the next id (one above the largest given since build, so an
  // id is never reused). Throws std::invalid_argument and changes nothing when it is bad.
  std::uint32_t add(const BodyDesc& desc);
  void remove(std::uint32_t id);
  // Takes back the last add (its id given again by the next).
  void discard_last();
  // Throw std::invalid_argument (nothing changed) on a non-finite value, a body that would reach
  // outside the box, or a velocity for a static body.
  void set_pose(std::uint32_t id, const Eigen::Vector3f& position,
                const Eigen::Quaternionf& orientation);
  void set_velocity(std::uint32_t id, const Eigen::Vector3f& velocity,
                    const Eigen::Vector3f& angular_velocity);
  // Whether a point of the box frame is closer to body b than clearance (inside: < 0).
  bool contains(std::size_t b, const Eigen::Vector3f& x_box, float clearance) const;
  // The largest speed of a body point relative to the box, m/s (for the time step's limit).
  float max_speed() const;
  // Moves the kinematic bodies by their velocities over dt, in the box frame: x += v dt, and the
  // orientation turned by |omega| dt about omega. A body that would reach beyond a wall is put
  // back inside (its extreme points, body_extreme_points, at the wall less margin) and its
  // velocity's component into that wall reversed: it reflects from the walls.
  // Moves the dynamic bodies as rigid bodies (docs/design.md, "Solid bodies"), in the world frame
  // of the sub-step's box `before`, by symplectic Euler: v += dt (F / M + g), omega += dt I^-1
  // (tau - omega x I omega), then x += dt v and the orientation turned by omega dt; F and tau are
  // the fluid's (forces(), plus the impulses of the projection), g along -y; then back into the
  // frame of `after` (the box at the new angle), and the contacts (walls and other bodies; see
  // separate() and contact_velocities()) resolved there.
  void advance(float dt, const Container& before, const Container& after, float gravity);

  // Mass properties of a body of unit density in its own frame (scale applied): volume, centre
  // of mass and the inertia tensor about it (primitives in closed form, meshes by the divergence
  // theorem over the signed tetrahedra of their triangles: Tonon 2004, "Explicit exact formulas
  // for the 3-D tetrahedron inertia tensor in terms of its vertex coordinates").
  struct MassProperties {
    double volume = 0;
    Eigen::Vector3d centre{0, 0, 0};
    Eigen::Matrix3d inertia = Eigen::Matrix3d::Zero();  // per unit density, kg m^2 / (kg/m^3)
  };
  static MassProperties mass_properties(const BodyDesc& body);

  // Friction as at the walls (wall_ghosts.h: wall_slip): before the forces stage, each boundary
  // particle's velocity in ctx.ghosts becomes the one the viscosity term sees, from the fluid
  // around it (after Adami, Hu & Adams 2012, eq. 23-24, with the walls' slip): with u_t the
  // tangential part (along the body's outward normal there) of the Shepard average of the
  // fluid's velocity relative to the body point, v = v_body + (2 slip - 1) u_t. No slip (0) is
  // Adami's 2 v_body - u for the tangential part, free slip (1) moves with the fluid along the
  // surface; the normal part stays the body's (mirroring it as the walls' images do moved
  // Müller's static figures: docs/design.md, "Friction at a body's surface"). A particle with
  // no fluid within h keeps the body's velocity. body_velocities() puts the body's own velocity
  // back after the forces stage (DFSPH's density solve takes it in D rho / Dt).
  void friction_velocities(StageContext& ctx, float slip);
  void body_velocities(StageContext& ctx) const;
  // After the forces stage: the reaction of the viscosity pair term (force_stage.cpp) between
  // the fluid and each body's boundary particles is added to forces() (with_viscosity false:
  // nothing).
  void viscous_forces(StageContext& ctx);

  // Removes the initial fluid points inside a body or nearer its surface than 0.35 of the
  // smallest cell (the boundary's mass ends at the surface, its outer particles about a/2
  // inside; a point nearer starts compressed against them and the first density solve throws
  // the water up: Floating.HeavyBoxReleasedAtRestNeverRises; docs/design.md, "Solid bodies").
  void remove_fluid_inside(std::vector<Eigen::Vector3f>& position,
                           std::vector<Eigen::Vector3f>& velocity) const;

  // Poses the boundary particles in the world for this sub-step's box and lists those within h
  // of the fluid's bounding box; WallGhosts::build takes them from positions()/velocities().
  void place(const Container& box, const Particles& fluid, float h);
  std::span<const Eigen::Vector3f> positions() const { return world_; }
  std::span<const Eigen::Vector3f> velocities() const { return world_velocity_; }
  // Each placed boundary particle's mass in fluid particle masses, m_b / m (its cell's volume
  // over the fluid's).
  std::span<const float> masses() const { return world_mass_; }

  // After the density stage. Müller's solver: the fluid's density takes each boundary
  // particle's own mass, every boundary entry of ctx.ghosts takes the extrapolated pressure
  // above (m_b/m times 1/rho_b and p_b/rho_b), and the pressure force the fluid puts on each
  // body is summed (forces()). DFSPH: m_b/m times 1/rho0, no pressure (the solves carry it), the
  // Shepard weights and the hydrostatic term (WallGhosts::body_hydrostatic).
  void mueller_boundary(StageContext& ctx);
  void dfsph_boundary(StageContext& ctx);
  // After DFSPH's density solve: the force of both solves' pressures on each body,
  // sum_i m (kappa_i + kappa^v_i) sum_b m grad W_ib over the sub-step's pairs.
  void dfsph_forces(StageContext& ctx, const DfsphFields& df);
  // The last sub-step's pressure force on each body and its torque about the body's position,
  // world frame, N and N m; in body order.
  const std::vector<BodyForce>& forces() const { return forces_; }
  // The same force per boundary particle of body b: each particle's place and the force on it,
  // both in the body's own frame (N; the particles out of the fluid's reach carry none).
  std::vector<SurfaceLoad> surface_loads(std::size_t b) const;

  struct Contact {
    int corrected = 0;  // fluid particles put back out of a body
    float deepest = 0;  // how far inside the deepest was, m
  };
  // The safety net after the walls' collision (see above). only: a single body (body order), or
  // every body when negative.
  // The momentum the projection takes from the fluid goes to the dynamic bodies (advance).
  Contact enforce(const Container& box, Particles& particles, std::ptrdiff_t only = -1);
  // The projection's impulses (enforce) into the dynamic bodies' velocities.
  void apply_impulses(const Container& box);
  // Fluid particles inside a body (must be 0 after every step).
  int count_inside(const Container& box, const Particles& particles) const;

 private:
  // A fluid lattice point this close to a body's surface, or closer, or inside, is removed
  // (remove_fluid_inside). Where a face runs through fluid lattice points, the points on it are
  // otherwise split by round-off, kept on one face and removed on another: a floating box of
  // 0.18 x 0.12 x 0.18 m at d = 0.02 m was pushed sideways by 14 N (its weight 19 N) and tipped
  // by 20-40 degrees (sph-report's floating_box;
  // BodySampling.FacesThroughLatticePointsAreSeededAlikeOnEverySide).
  float face_tolerance() const { return 0.01f * cell_.minCoeff(); }
  struct Pose {
    Eigen::Matrix3f rotation;  // box frame from body frame
    Eigen::Vector3f position;  // box frame
  };
  struct Body {
    BodyState state;
    BodyGeometry geometry;
    Pose pose;  // of state, as a matrix
    // Dynamic bodies: mass, centre of mass (body frame) and the inertia tensor about it (body
    // frame) and its inverse; the last sub-step's acceleration (box frame) for the boundary
    // pressure's extrapolation.
    float mass = 0;
    Eigen::Vector3f centre{0, 0, 0};
    Eigen::Matrix3f inertia = Eigen::Matrix3f::Zero(), inverse_inertia = Eigen::Matrix3f::Zero();
    Eigen::Vector3f accel{0, 0, 0};
    // The projection's impulse on it, per unit fluid particle mass (world frame; the angular
    // one about the body's origin), until apply_impulses.
    Eigen::Vector3f impulse{0, 0, 0}, angular_impulse{0, 0, 0};
    std::vector<Eigen::Vector3f> surface;  // points on its surface (body frame), for contacts
  };
  std::vector<Body> bodies_;
  std::vector<Eigen::Vector3f> local_;  // boundary particles, body frame, grouped by body
  std::vector<std::uint32_t> body_of_;  // per boundary particle
  std::vector<float> compression_;      // per boundary particle: rho_b / rho0 - 1, last
                                        // sub-step (Müller's solver)
  std::vector<float> mass_ratio_;       // per boundary particle: m_b / m
  std::vector<Eigen::Vector3f> world_, world_velocity_, world_accel_;
  std::vector<float> world_mass_;      // mass_ratio_ of each entry of world_
  std::vector<std::uint32_t> placed_;  // boundary particle of each entry of world_
  std::vector<BodyForce> forces_;
  std::vector<Eigen::Vector3f> entry_force_;  // world frame, per entry of world_ (add_force)
  Eigen::Vector3f omega_{0, 0, 0};
  Eigen::Matrix3f world_from_box_ = Eigen::Matrix3f::Identity();
  Eigen::Vector3f cell_{0, 0, 0}, half_box_{0, 0, 0};
  float depth_ = 0;
  float fluid_mass_ = 0;  // the fluid particle mass of the last sub-step
  std::uint32_t next_id_ = 1;
  void add_force(std::uint32_t entry, const Eigen::Vector3f& f);
  // Contacts of the dynamic bodies with the walls and the other bodies, in the box frame
  // (docs/design.md, "Moving bodies"). separate(): dynamic body b and each body or wall it reaches
  // into are moved apart to touching (the deepest point's penetration, shared by the inverse
  // masses with a dynamic other); fixed (by body order; empty: none): dynamic bodies that are not
  // moved here, and when given, the dynamic bodies not in it are passed over.
  // contact_velocities(): sequential impulses (Catto 2005, "Iterative dynamics with temporal
  // coherence", GDC) at up to nine points of each touching pair, each point's normal impulse
  // accumulated over the iterations and kept >= 0, its friction within the Coulomb cone of it,
  // warm-started from the last sub-step's impulses at the same points.
  void separate(std::size_t b, std::span<const char> fixed);
  void contact_velocities(float dt, float gravity, float restitution);
  struct ContactImpulse {
    std::uint64_t key;        // the pair and the surface point (contact_velocities)
    float normal;             // accumulated normal impulse, N s
    Eigen::Vector3f tangent;  // accumulated friction impulse, N s, box frame
  };
  std::vector<ContactImpulse> contact_impulses_;  // the last sub-step's, sorted by key
  void set_pose_from_state(Body& body);
  // Appends the boundary particles of bodies_[b], sampled on its own lattice (see the head of
  // this file), with their masses.
  void sample(std::size_t b);
  // The same for a sphere or capsule: layers that follow its surface (see sample()).
  void sample_layers(std::size_t b);
  // The velocity of body b's point x (box frame) relative to the box, m/s.
  Eigen::Vector3f point_velocity(std::size_t b, const Eigen::Vector3f& x_box) const;
};

}  // namespace sph
