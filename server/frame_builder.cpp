#include "frame_builder.h"

#include <cmath>
#include <cstring>

#include "compact_frame.h"
#include "topics.h"
#include "wire_encode.h"

namespace sph::server {

bool build_particle_frame(const SimState& s, v1::ParticleFrame& frame, bool with_positions) {
  const Simulation& sim = s.sim;
  const Particles& p = sim.particles();
  const std::size_t n = p.size();
  frame.Clear();
  frame.set_protocol_version(net::kProtocolVersion);
  frame.set_frame(sim.frame());
  frame.set_sim_time(sim.time());
  frame.set_particle_count(static_cast<std::uint32_t>(n));
  frame.set_revision(s.revision);
  // Vector3f is packed (12 bytes), so the position array is already the wire layout.
  if (with_positions)
    frame.mutable_positions()->assign(reinterpret_cast<const char*>(p.position_data()),
                                      n * 3 * sizeof(float));
  const float* xyz = p.position_data();
  for (std::size_t i = 0; i < 3 * n; ++i)
    if (!std::isfinite(xyz[i])) return false;
  net::fill_orientation(sim.orientation(), *frame.mutable_orientation());
  for (int k = 0; k < 3; ++k) frame.add_box_size(sim.scene().box_size[k]);
  frame.set_particle_radius(0.5f * sim.spacing());
  for (const BodyState& body : sim.bodies()) net::fill_body_pose(body, *frame.add_bodies());
  v1::StepStats& stats = *frame.mutable_stats();
  net::fill_stats(sim.last_stats(), stats);
  stats.set_mesh_ms(s.mesh_ms);
  stats.set_mesh_frames(s.mesh_frames);
  stats.set_steps_per_second(s.steps_per_second);
  stats.set_publish_ms(s.publish_ms);
  stats.set_compact_ms(s.compact_ms);
  return true;
}

void add_speed(const SimState& s, v1::ParticleFrame& frame) {
  const auto& v = s.sim.particles().velocity;
  std::string& out = *frame.mutable_speed();
  out.resize(v.size() * sizeof(float));
  char* dst = out.data();
  for (std::size_t i = 0; i < v.size(); ++i) {
    const float speed = v[i].norm();
    std::memcpy(dst + i * sizeof(float), &speed, sizeof(float));
  }
}

void compute_speeds(const SimState& s, std::vector<float>& speed) {
  const auto& v = s.sim.particles().velocity;
  speed.resize(v.size());
  for (std::size_t i = 0; i < v.size(); ++i) speed[i] = v[i].norm();
}

void add_speed(std::span<const float> speed, v1::ParticleFrame& frame) {
  frame.mutable_speed()->assign(reinterpret_cast<const char*>(speed.data()), speed.size_bytes());
}

void build_compact_frame(const SimState& s, const v1::ParticleFrame& header,
                         v1::CompactParticleFrame& frame) {
  const Particles& p = s.sim.particles();
  net::compact_header(header, frame);
  net::encode_compact_positions(std::span<const float>(p.position_data(), 3 * p.size()),
                                s.sim.spacing(), frame);
}

void add_compact_speed(std::span<const float> speed, v1::CompactParticleFrame& frame) {
  net::encode_compact_speeds(speed, frame);
}

SurfaceMeshSettings mesh_settings(const SimState& s) {
  const Simulation& sim = s.sim;
  SurfaceMeshSettings settings;
  settings.support_radius = sim.support_radius();
  settings.spacing = sim.spacing();
  settings.grid_spacing = static_cast<float>(s.server.mesh_spacing) * sim.support_radius();
  settings.box_size = sim.scene().box_size;
  settings.orientation = sim.orientation();
  return settings;
}

zmq::message_t serialise(const google::protobuf::MessageLite& message) {
  zmq::message_t out(message.ByteSizeLong());
  message.SerializeWithCachedSizesToArray(static_cast<std::uint8_t*>(out.data()));
  return out;
}

}  // namespace sph::server
