// The server's side of the wire codec: the simulation library's plain types into the generated
// messages (proto/sph.proto) and back. Clients never need these: what they know about parameters
// (names, units, ranges, restart-only) comes from the State the server sends (common/codec.h reads
// it).
#pragma once

#include <map>
#include <optional>
#include <string>

#include "codec.h"
#include "server_parameters.h"
#include "sph.pb.h"
#include "sph/parameters.h"
#include "sph/simulation.h"
#include "sph/surface_mesh.h"

namespace sph::net {

// --- Parameters <-> State ------------------------------------------------------------------------

// Fills state.parameters from the simulation's table, then the server's. `requested` is what was
// last set, `in_effect` what the running scene was built with: they differ only for needs_restart
// parameters, which then show has_pending / pending_value.
void fill_parameters(const Parameters& requested, const Parameters& in_effect,
                     const server::ServerParameters& server, v1::State& state);

// The values in effect as listed in a State (parameters missing from it keep their defaults).
Parameters parameters_in_effect(const v1::State& state);
// The values a restart would use: pending values where there are any.
Parameters parameters_requested(const v1::State& state);

// A Set command's values applied to both tables, all or nothing (server::apply_values).
std::optional<std::string> apply_values(const google::protobuf::Map<std::string, double>& values,
                                        Parameters& sim, server::ServerParameters& server);

// --- Statistics and frames -----------------------------------------------------------------------

void fill_stats(const StepStats& stats, v1::StepStats& out);

// Mesh arrays into a MeshFrame (counts and packed bytes; frame, time and orientation are the
// caller's).
void fill_mesh(const SurfaceMesh& mesh, v1::MeshFrame& out);
// A MeshFrame back into a SurfaceMesh; false (and `mesh` cleared) when the frame is inconsistent.
bool decode_mesh(const v1::MeshFrame& frame, SurfaceMesh& mesh);

// --- Solid bodies --------------------------------------------------------------------------------

// A body's shape, kind and sizes (and a mesh's triangles), without its pose.
void fill_body_shape(const BodyState& body, v1::BodyShape& out);
// Its pose and velocities, box frame.
void fill_body_pose(const BodyState& body, v1::BodyPose& out);

// Quaternion as [w, x, y, z].
void fill_orientation(const Eigen::Quaternionf& q, google::protobuf::RepeatedField<float>& out);

}  // namespace sph::net
