// sphctl's output: the state as text or JSON, and one line (or JSON object) per published frame.
#pragma once

#include <cstddef>
#include <string>

#include "client.h"
#include "sph.pb.h"

namespace sphctl {

// protobuf's JSON mapping, field names as in the .proto, defaults printed too.
std::string to_json(const google::protobuf::Message& message);

std::string state_text(const sph::v1::State& state);

// The State's bodies as a table (id, shape, kind, position, velocity, sizes), or a JSON array
// of BodyShape messages without a mesh's vertex and index bytes.
std::string bodies_text(const sph::v1::State& state);
std::string bodies_json(const sph::v1::State& state);

// One line per message, or with `json` one JSON object on one line. Bulk arrays (positions,
// vertices) are not printed, only their byte counts.
std::string frame_line(const sph::net::Published& msg, std::size_t body_bytes, bool json);

}  // namespace sphctl
