// The "one viewer" of the soak test: reads every particle frame and turns the frame counter the
// server stamps on it (steps since restart) into a step rate over a time window.
#pragma once

#include <chrono>
#include <cstdint>
#include <optional>
#include <zmq.hpp>

#include "client.h"

namespace sph::soak {

class StepRateMeter {
 public:
  StepRateMeter(zmq::context_t& context, const std::string& pub,
                const net::ClientSecurity& security);

  // Reads frames for `how_long`; returns steps per second over that window (first to last frame
  // seen in it), nullopt when fewer than two frames arrived.
  std::optional<double> measure(std::chrono::milliseconds how_long);
  std::uint64_t frames() const { return frames_; }

 private:
  net::Subscriber sub_;
  std::uint64_t frames_ = 0;
};

}  // namespace sph::soak
