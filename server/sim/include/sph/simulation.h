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
  float particle_mass() const;             // kg
  // One entry per scene body, in the scene's order (empty without bodies).
  const std::vector<BodyForce>& body_forces() const;
  // The boundary particles of body b in the box frame (bodies.h).
  std::vector<Eigen::Vector3f> body_boundary_particles(std::size_t b) const;

  ~Simulation();
  Simulation(Simulation&&) noexcept;
  Simulation& operator=(Simulation&&) noexcept;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace sph
