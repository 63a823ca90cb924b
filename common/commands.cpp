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

v1::Command add_body(v1::Body body) {
  v1::Command c;
  *c.mutable_add_body()->mutable_body() = std::move(body);
  return c;
}

v1::Command remove_body(std::uint32_t id) {
  v1::Command c;
  c.mutable_remove_body()->set_id(id);
  return c;
}

v1::Command move_body(std::uint32_t id, const BodyMotion& motion) {
  v1::Command c;
  v1::MoveBody& m = *c.mutable_move_body();
  m.set_id(id);
  const auto put = [](const auto& values, google::protobuf::RepeatedField<double>* out) {
    if (values)
      for (double v : *values) out->Add(v);
  };
  put(motion.position, m.mutable_position());
  put(motion.orientation, m.mutable_orientation());
  put(motion.velocity, m.mutable_velocity());
  put(motion.angular_velocity, m.mutable_angular_velocity());
  return c;
}

v1::Command seek(double sim_time) {
  v1::Command c;
  c.mutable_seek()->set_sim_time(sim_time);
  return c;
}

v1::Command speed(double speed) {
  v1::Command c;
  c.mutable_speed()->set_speed(speed);
  return c;
}

}  // namespace sph::net::commands
