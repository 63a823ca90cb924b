// One builder per Command kind (proto/sph.proto). Every client (sphctl through CommandClient, the
// viewer's command worker, tests) builds its commands here; CommandClient::send fills
// protocol_version and request_id.
#pragma once

#include <cstdint>
#include <map>
#include <string>

#include "sph.pb.h"

namespace sph::net::commands {

v1::Command get_state();
v1::Command set(const std::map<std::string, double>& values);
v1::Command set(const std::string& name, double value);
v1::Command restart();
v1::Command pause();
v1::Command resume();
v1::Command step(std::uint32_t count);
v1::Command load_scene_json(std::string json);

}  // namespace sph::net::commands
