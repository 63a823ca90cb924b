// What the simulation thread owns: the simulation and the server-side state around it (paused,
// revision, the values the running scene was built with). Only the simulation thread touches it.
#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "server_parameters.h"
#include "sph.pb.h"
#include "sph/simulation.h"

namespace sph::server {

struct SimState {
  SimState(const SceneDesc& scene, std::size_t max_particles_, const ServerParameters& server_,
           std::string scene_dir_ = "")
      : sim(scene),
        in_effect(sim.parameters()),
        server(server_),
        max_particles(max_particles_),
        scene_dir(std::move(scene_dir_)) {}

  Simulation sim;
  Parameters in_effect;     // what the running scene was built with (needs_restart values)
  ServerParameters server;  // the server's table: mesh spacing and rate
  bool paused = false;
  std::uint64_t revision = 1;  // grows with every change
  // Grows with every restart and new scene: snapshots taken before it are stale (MeshWorker).
  std::uint64_t generation = 1;
  std::size_t max_particles;
  std::string scene_dir;  // ServerConfig::scene_dir

  // A "step N" in progress: steps still to take and the request to answer when they are done.
  std::uint32_t steps_remaining = 0;
  std::optional<std::uint64_t> step_ticket;
  std::uint64_t step_request_id = 0;

  // Statistics the server adds to the simulation's own.
  double steps_per_second = 0;
  double mesh_ms = 0;  // last mesh build; 0 while nobody wants meshes
  std::uint64_t mesh_frames = 0;
  double publish_ms = 0;
  double compact_ms = 0;  // last compact frame encoding (all its forms); 0 while nobody wants one

  // The bodies' shapes as State lists them, built once per revision (every body added or removed,
  // every restart and new scene is a new revision): make_state runs for every snapshot, and a
  // mesh's triangles need not be encoded again each time.
  mutable std::uint64_t body_shapes_revision = 0;
  mutable std::vector<v1::BodyShape> body_shapes;
};

// The State message for clients: every parameter with unit, range and pending value.
v1::State make_state(const SimState& s);

}  // namespace sph::server
