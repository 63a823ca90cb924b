// One builder per Command kind (proto/sph.proto). Every client (sphctl through CommandClient, the
// viewer's command worker, tests) builds its commands here; CommandClient::send fills
// protocol_version and request_id.
#pragma once

#include <array>
#include <cstdint>
#include <map>
#include <optional>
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
// Solid bodies: `body` as in a scene file (proto/scene.proto `Body`, its kind included).
v1::Command add_body(v1::Body body);
v1::Command remove_body(std::uint32_t id);
// Each part left out keeps what the body has (proto/sph.proto MoveBody); box frame.
struct BodyMotion {
  std::optional<std::array<double, 3>> position;          // m
  std::optional<std::array<double, 4>> orientation;       // [w, x, y, z]
  std::optional<std::array<double, 3>> velocity;          // m/s
  std::optional<std::array<double, 3>> angular_velocity;  // rad/s
};
v1::Command move_body(std::uint32_t id, const BodyMotion& motion);
// Only sph-replay serves these (a live server answers NOT_LIVE): docs/recording.md.
v1::Command seek(double sim_time);
v1::Command speed(double speed);

}  // namespace sph::net::commands
