// The public face of the simulation library: build a scene, step it, read particles and
// statistics. No sockets, no protobuf: the server, tools and tests all drive this class.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <cstdint>
#include <memory>
#include <string_view>

#include "sph/parameters.h"
#include "sph/particles.h"
#include "sph/scene.h"
#include "sph/stats.h"

namespace sph {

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

  ~Simulation();
  Simulation(Simulation&&) noexcept;
  Simulation& operator=(Simulation&&) noexcept;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace sph
