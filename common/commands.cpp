#include "commands.h"

namespace sph::net::commands {

v1::Command get_state() {
  v1::Command c;
  c.mutable_get_state();
  return c;
}

v1::Command set(const std::map<std::string, double>& values) {
  v1::Command c;
  auto& out = *c.mutable_set()->mutable_values();
  for (const auto& [name, value] : values) out[name] = value;
  return c;
}

v1::Command set(const std::string& name, double value) {
  return set(std::map<std::string, double>{{name, value}});
}

v1::Command restart() {
  v1::Command c;
  c.mutable_restart();
  return c;
}

v1::Command pause() {
  v1::Command c;
  c.mutable_pause();
  return c;
}

v1::Command resume() {
  v1::Command c;
  c.mutable_resume();
  return c;
}

v1::Command step(std::uint32_t count) {
  v1::Command c;
  c.mutable_step()->set_count(count);
  return c;
}

v1::Command load_scene_json(std::string json) {
  v1::Command c;
  c.mutable_load_scene()->set_json(std::move(json));
  return c;
}

}  // namespace sph::net::commands
