// Builds the published messages from the simulation thread's state: particle frames (with speed
// only when someone wants it) and surface mesh frames, serialised straight into ZeroMQ messages.
#pragma once

#include <zmq.hpp>

#include "sim_state.h"
#include "sph.pb.h"
#include "sph/surface_mesh.h"

namespace sph::server {

// Fills everything but the per-particle speed. Returns false (frame unusable) if a position is
// not finite, which the simulation promises never to leave; nothing non-finite is published.
bool build_particle_frame(const SimState& s, v1::ParticleFrame& frame);
// Adds the per-particle speed |v|, m/s.
void add_speed(const SimState& s, v1::ParticleFrame& frame);

// Builds the surface mesh of the current particles and the frame that carries it; returns the
// build time in ms (marching cubes only, not the packing).
double build_mesh_frame(const SimState& s, SurfaceMesher& mesher, SurfaceMesh& scratch,
                        v1::MeshFrame& frame);

zmq::message_t serialise(const google::protobuf::MessageLite& message);

}  // namespace sph::server
