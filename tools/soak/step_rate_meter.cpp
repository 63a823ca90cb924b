#include "step_rate_meter.h"

#include "topics.h"

namespace sph::soak {

using Clock = std::chrono::steady_clock;

StepRateMeter::StepRateMeter(zmq::context_t& context, const std::string& pub,
                             const net::ClientSecurity& security)
    : sub_(context, pub, 16, security) {
  sub_.subscribe(net::kTopicParticles);
}

std::optional<double> StepRateMeter::measure(std::chrono::milliseconds how_long) {
  const auto until = Clock::now() + how_long;
  std::optional<std::uint64_t> first_frame;
  std::uint64_t last_frame = 0;
  Clock::time_point first_time, last_time;
  while (Clock::now() < until) {
    auto msg = sub_.poll(std::chrono::milliseconds(20));
    if (!msg || !msg->particles()) continue;
    ++frames_;
    const auto now = Clock::now();
    const std::uint64_t frame = msg->particles()->frame();
    if (!first_frame) {
      first_frame = frame;
      first_time = now;
    }
    last_frame = frame;
    last_time = now;
  }
  const double seconds = std::chrono::duration<double>(last_time - first_time).count();
  if (!first_frame || seconds <= 0 || last_frame < *first_frame) return std::nullopt;
  return static_cast<double>(last_frame - *first_frame) / seconds;
}

}  // namespace sph::soak
