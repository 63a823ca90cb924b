// The public face of the simulation library: build a scene, step it, read particles and
// statistics. No sockets, no protobuf: the server, tools and tests all drive this class.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <cstdint>
#include <memory>
#include <string_view>
#include <vector>

#include "sph/parameters.h"
#include "sph/particles.h"
#include "sph/scene.h"
#include "sph/stats.h"

namespace sph {

// The fluid's pressure force on a solid body (sph/scene.h: BodyDesc) over the last sub-step, and
// its torque about the body's position, world frame (bodies.h: how it is summed).
struct BodyForce {
  Eigen::Vector3f force{0, 0, 0};   // N
  Eigen::Vector3f torque{0, 0, 0};  // N m
};

// The fluid's force on one boundary particle of a body over the last sub-step (pressure and
// viscosity), with the particle's place, both in the body's own frame: a body's load per area,
// e.g. the pressure on one face (bodies.h).
struct SurfaceLoad {
  Eigen::Vector3f position{0, 0, 0};  // m, body frame
  Eigen::Vector3f force{0, 0, 0};     // N, body frame
};

// A solid body as it is now (sph/scene.h: BodyDesc for its shape; docs/design.md, "Solid
// bodies"). Poses and velocities are in the box frame (at the box's angle 0; the box's rotation
// carries every body along), velocities relative to the box.
struct BodyState {
  // Unique within a Simulation: the scene's bodies get 1..n in the scene's order, each added one
  // the next id (one above the largest given since the last restart()/load(); never reused), and
  // restart()/load() start again from the scene's bodies, numbered 1..n.
  std::uint32_t id = 0;
  BodyDesc desc;  // shape, kind, sizes, density, mesh, as given (its pose: the initial one)
  Eigen::Vector3f position{0, 0, 0};                                // box frame, m
  Eigen::Quaternionf orientation = Eigen::Quaternionf::Identity();  // box frame from body frame
  Eigen::Vector3f velocity{0, 0, 0};                                // box frame, m/s
  Eigen::Vector3f angular_velocity{0, 0, 0};                        // box frame, rad/s
};

class Simulation {
 public:
  // Throws std::invalid_argument with a message a user can act on when the scene is invalid.
  explicit Simulation(const SceneDesc& scene);

  // Applies every live parameter at once; values marked needs_restart are kept and applied by
  // restart(). Values must have passed check_parameter (throws std::invalid_argument otherwise).
  void set_parameters(const Parameters& params);
  const Parameters& parameters() const;  // as last set (pending restart values included)

  // Rebuilds the scene with the current parameters (particle count included).
  void restart();
  // Replaces the scene (and its parameters) and rebuilds.
  void load(const SceneDesc& scene);

  // Advances by one user time step (parameters().time_step), in sub-steps where the stability
  // limits require. Never leaves a non-finite value in the particle arrays.
  const StepStats& step();
  const StepStats& last_stats() const;

  double time() const;          // simulated time since restart, s
  std::uint64_t frame() const;  // steps since restart
  const Particles& particles() const;
  Particles& particles_mutable();  // for tests and validation set-ups (initial perturbations)
  const SceneDesc& scene() const;

  Eigen::Quaternionf orientation() const;  // of the box, world from box frame
  float support_radius() const;            // h, m
  float spacing() const;                   // initial lattice spacing d, m
  // The initial lattice's spacing along each box axis, m (fluid_fill: the cells fit each block,
  // so they are not quite cubes; d is the cube root of their volume).
  Eigen::Vector3f cell() const;
  float particle_mass() const;  // kg
  // One entry per body, in body order: the order of bodies() (the scene's bodies in the scene's
  // order, then those added; remove_body takes its entry out). Empty without bodies.
  const std::vector<BodyForce>& body_forces() const;
  // The boundary particles of body b (body order) in the box frame (bodies.h).
  std::vector<Eigen::Vector3f> body_boundary_particles(std::size_t b) const;
  // Its last sub-step's load per boundary particle (SurfaceLoad; body order).
  std::vector<SurfaceLoad> body_surface_loads(std::size_t b) const;

  // The bodies now, in body order.
  std::vector<BodyState> bodies() const;
  // Each throws std::invalid_argument naming what was wrong (unknown id, a body outside the box,
  // a bad size/density/kind, a pose or velocity that is not finite) and then changes nothing.
  // add_body removes the fluid particles inside the new body (signed distance < 0): the water it
  // displaces goes, as the scene's bodies displace theirs at the start (fluid_removed_by_last_add
  // tells how many). Returns the new body's id.
  std::uint32_t add_body(const BodyDesc& desc);
  void remove_body(std::uint32_t id);
  // Static bodies may be moved too (teleported); kinematic ones take velocity for their motion;
  // dynamic ones take both as their new state. A pose that lands in the fluid pushes the fluid
  // particles inside out onto the body's surface at once (the projection of bodies.h; counted in
  // the next step's StepStats::body_corrections), so the fluid keeps its mass.
  void set_body_pose(std::uint32_t id, const Eigen::Vector3f& position,
                     const Eigen::Quaternionf& orientation);
  // Refused for a static body.
  void set_body_velocity(std::uint32_t id, const Eigen::Vector3f& velocity,
                         const Eigen::Vector3f& angular_velocity);
  std::size_t fluid_removed_by_last_add() const;

  ~Simulation();
  Simulation(Simulation&&) noexcept;
  Simulation& operator=(Simulation&&) noexcept;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace sph
