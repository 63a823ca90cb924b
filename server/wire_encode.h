// The server's side of the wire codec: the simulation library's plain types into the generated
// messages (proto/sph.proto) and back. Clients never need these: what they know about parameters
// (names, units, ranges, restart-only) comes from the State the server sends (common/codec.h reads
// it).
#pragma once

#include <map>
#include <optional>
#include <string>

#include "codec.h"
#include "sph.pb.h"
#include "sph/parameters.h"
#include "sph/simulation.h"
#include "sph/surface_mesh.h"

namespace sph::net {

// --- Parameters <-> State ------------------------------------------------------------------------

// Fills state.parameters from the parameter table. `requested` is what was last set, `in_effect`
// what the running scene was built with: they differ only for needs_restart parameters, which then
// show has_pending / pending_value.
void fill_parameters(const Parameters& requested, const Parameters& in_effect, v1::State& state);

// The values in effect as listed in a State (parameters missing from it keep their defaults).
Parameters parameters_in_effect(const v1::State& state);
// The values a restart would use: pending values where there are any.
Parameters parameters_requested(const v1::State& state);

// Applies a partial set of values to `params`, all or nothing: on the first unknown name,
// non-finite or out-of-range value it returns the error message (naming the parameter) and leaves
// `params` unchanged.
std::optional<std::string> apply_values(const std::map<std::string, double>& values,
                                        Parameters& params);
std::optional<std::string> apply_values(const google::protobuf::Map<std::string, double>& values,
                                        Parameters& params);

// --- Statistics and frames -----------------------------------------------------------------------

void fill_stats(const StepStats& stats, v1::StepStats& out);

// Mesh arrays into a MeshFrame (counts and packed bytes; frame, time and orientation are the
// caller's).
void fill_mesh(const SurfaceMesh& mesh, v1::MeshFrame& out);
// A MeshFrame back into a SurfaceMesh; false (and `mesh` cleared) when the frame is inconsistent.
bool decode_mesh(const v1::MeshFrame& frame, SurfaceMesh& mesh);

// Quaternion as [w, x, y, z].
void fill_orientation(const Eigen::Quaternionf& q, google::protobuf::RepeatedField<float>& out);

}  // namespace sph::net
