// libprotobuf logs one ERROR line for every message it rejects (a string field with invalid
// UTF-8, say), so a client sending such commands in a loop could flood the server's stderr. This
// routes protobuf's log through a limiter: at most `burst` lines per `window`, then one line
// saying how many were left out. Parse failures are still answered (MALFORMED) as before.
#pragma once

#include <chrono>
#include <cstdint>
#include <functional>
#include <mutex>
#include <string>

namespace sph::server {

class LogLimiter {
 public:
  using Clock = std::chrono::steady_clock;
  using Sink = std::function<void(const std::string&)>;
  LogLimiter(Sink sink, int burst, Clock::duration window);
  // Writes `line` unless the window's budget is spent; the first line of a new window is
  // preceded by a count of the lines dropped in the windows before it.
  void log(const std::string& line, Clock::time_point now = Clock::now());
  std::uint64_t dropped_total() const;

 private:
  Sink sink_;
  int burst_;
  Clock::duration window_;
  mutable std::mutex mutex_;
  Clock::time_point window_start_{};
  int in_window_ = 0;
  std::uint64_t dropped_pending_ = 0, dropped_total_ = 0;
};

// Installs a process-wide LogLimiter (5 lines per 10 s, to stderr) as libprotobuf's log handler.
void install_protobuf_log_limiter();

// For tests: routes protobuf's log through `limiter` (nullptr restores the default handler).
void route_protobuf_log(LogLimiter* limiter);

}  // namespace sph::server
