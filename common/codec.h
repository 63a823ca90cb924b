// The wire codec: the one place that translates between the simulation library's plain types and
// the generated protobuf messages (proto/sph.proto).
#pragma once

#include <cstddef>
#include <cstdint>
#include <map>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "sph/parameters.h"
#include "sph/simulation.h"
#include "sph.pb.h"
#include "sph/surface_mesh.h"

namespace sph::net {

// --- Packed arrays -------------------------------------------------------------------------------
// Arrays travel as little-endian packed bytes (float32 / uint32), ready for a GL buffer.

std::string pack_floats(std::span<const float> values);
void pack_floats(std::span<const float> values, std::string& out);

// Decodes `bytes` into `out`. Returns false (and leaves `out` empty) when the byte count is not
// `expected_count` * 4, or when expected_count is nullopt and the byte count is not a multiple
// of 4.
bool unpack_floats(std::string_view bytes, std::vector<float>& out,
                   std::optional<std::size_t> expected_count = std::nullopt);
bool unpack_uints(std::string_view bytes, std::vector<std::uint32_t>& out,
                  std::optional<std::size_t> expected_count = std::nullopt);

// An error message when the frame's arrays do not match its counts (or hold non-finite values),
// nullopt when it is consistent. Subscribers drop frames that fail these checks.
std::optional<std::string> check_particle_frame(const v1::ParticleFrame& frame);
std::optional<std::string> check_mesh_frame(const v1::MeshFrame& frame);

// --- Parameters <-> State ------------------------------------------------------------------------

// Fills state.parameters from the parameter table. `requested` is what was last set, `in_effect`
// what the running scene was built with: they differ only for needs_restart parameters, which then
// show has_pending / pending_value.
void fill_parameters(const Parameters& requested, const Parameters& in_effect, v1::State& state);

// The values in effect as listed in a State (parameters missing from it keep their defaults).
Parameters parameters_in_effect(const v1::State& state);
// The values a restart would use: pending values where there are any.
Parameters parameters_requested(const v1::State& state);

// One parameter of a State by name, nullptr when absent.
const v1::ParameterState* find_parameter(const v1::State& state, std::string_view name);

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
