// Builds the published messages from the simulation thread's state: particle frames (with speed
// only when someone wants it) and surface mesh frames, serialised straight into ZeroMQ messages.
#pragma once

#include <span>
#include <vector>
#include <zmq.hpp>

#include "sim_state.h"
#include "sph.pb.h"
#include "sph/surface_mesh.h"

namespace sph::server {

// Fills everything but the per-particle speed (the positions only when `with_positions`: a
// compact frame takes its header from here). Returns false (frame unusable) if a position is not
// finite, which the simulation promises never to leave; nothing non-finite is published.
bool build_particle_frame(const SimState& s, v1::ParticleFrame& frame, bool with_positions = true);
// The per-particle speed |v|, m/s, computed once for every form that carries it.
void compute_speeds(const SimState& s, std::vector<float>& speed);
// Adds the per-particle speed |v|, m/s.
void add_speed(const SimState& s, v1::ParticleFrame& frame);
void add_speed(std::span<const float> speed, v1::ParticleFrame& frame);

// The compact form (common/compact_frame.h) of the current particles, its header copied from
// `header` (a frame build_particle_frame filled). Positions only; add_compact_speed adds speeds.
void build_compact_frame(const SimState& s, const v1::ParticleFrame& header,
                         v1::CompactParticleFrame& frame);
void add_compact_speed(std::span<const float> speed, v1::CompactParticleFrame& frame);

// The mesher's settings for the current scene and the server table's mesh_spacing (the mesh
// itself is built on the mesh worker, server/mesh_worker.h).
SurfaceMeshSettings mesh_settings(const SimState& s);

zmq::message_t serialise(const google::protobuf::MessageLite& message);

}  // namespace sph::server
