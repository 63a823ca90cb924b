// Shared pieces of the end-to-end tests: paths of the real binaries, small-scene server options,
// and waiting for published messages.
#pragma once

#include <chrono>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "client.h"
#include "process.h"
#include "topics.h"

namespace sph::test {

inline const std::string kServerBin = SPH_SERVER_BIN;
inline const std::string kSphctlBin = SPHCTL_BIN;

// A few hundred particles and one thread keep every test quick on a shared 2-core machine.
inline std::vector<std::string> small_server(std::vector<std::string> extra = {}) {
  std::vector<std::string> args{"--threads", "1", "--set", "particle_count=300"};
  args.insert(args.end(), extra.begin(), extra.end());
  return args;
}

using Millis = std::chrono::milliseconds;

// Polls until `pred` accepts a message or `timeout` passes; returns the accepted message.
inline std::optional<net::Published> wait_for(
    net::Subscriber& sub, const std::function<bool(const net::Published&)>& pred,
    Millis timeout = Millis(5000)) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (std::chrono::steady_clock::now() < deadline) {
    auto msg = sub.poll(Millis(50));
    if (msg && pred(*msg)) return msg;
  }
  return std::nullopt;
}

inline std::optional<net::Published> wait_for_frame(net::Subscriber& sub,
                                                    Millis timeout = Millis(5000)) {
  return wait_for(
      sub, [](const net::Published& m) { return m.particles() != nullptr; }, timeout);
}

// Whether the server still steps: a particle frame later than the next one arrives.
inline bool keeps_stepping(zmq::context_t& ctx, const std::string& pub) {
  net::Subscriber sub(ctx, pub);
  sub.subscribe(net::kTopicParticles);
  const auto f1 = wait_for_frame(sub);
  return f1 && wait_for(sub, [&](const net::Published& m) {
           return m.particles() && m.particles()->frame() > f1->particles()->frame();
         });
}

}  // namespace sph::test
