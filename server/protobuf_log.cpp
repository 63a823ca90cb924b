#include "protobuf_log.h"

#include <google/protobuf/stubs/logging.h>

#include <iostream>

namespace sph::server {

LogLimiter::LogLimiter(Sink sink, int burst, Clock::duration window)
    : sink_(std::move(sink)), burst_(burst), window_(window) {}

void LogLimiter::log(const std::string& line, Clock::time_point now) {
  std::lock_guard lock(mutex_);
  if (in_window_ == 0 || now - window_start_ >= window_) {
    window_start_ = now;
    in_window_ = 0;
    if (dropped_pending_ > 0) {
      std::string note = "(";
      note += std::to_string(dropped_pending_);
      note += " more protobuf log lines were left out, see above)";
      sink_(note);
      dropped_pending_ = 0;
    }
  }
  if (in_window_ < burst_) {
    ++in_window_;
    sink_(line);
  } else {
    ++dropped_pending_;
    ++dropped_total_;
  }
}

std::uint64_t LogLimiter::dropped_total() const {
  std::lock_guard lock(mutex_);
  return dropped_total_;
}

namespace {

LogLimiter* g_limiter = nullptr;
google::protobuf::LogHandler* g_previous = nullptr;
bool g_routed = false;

const char* level_name(google::protobuf::LogLevel level) {
  switch (level) {
    case google::protobuf::LOGLEVEL_INFO:
      return "INFO";
    case google::protobuf::LOGLEVEL_WARNING:
      return "WARNING";
    case google::protobuf::LOGLEVEL_ERROR:
      return "ERROR";
    case google::protobuf::LOGLEVEL_FATAL:
      return "FATAL";
  }
  return "LOG";
}

void handler(google::protobuf::LogLevel level, const char* file, int line,
             const std::string& message) {
  const std::string text = std::string("libprotobuf ") + level_name(level) + " " + file + ":" +
                           std::to_string(line) + "] " + message;
  if (g_limiter != nullptr && level != google::protobuf::LOGLEVEL_FATAL)
    g_limiter->log(text);
  else
    std::cerr << text << std::endl;
}

}  // namespace

void route_protobuf_log(LogLimiter* limiter) {
  g_limiter = limiter;
  if (limiter != nullptr && !g_routed) {
    g_previous = google::protobuf::SetLogHandler(&handler);
    g_routed = true;
  } else if (limiter == nullptr && g_routed) {
    google::protobuf::SetLogHandler(g_previous);
    g_routed = false;
  }
}

void install_protobuf_log_limiter() {
  static LogLimiter limiter([](const std::string& line) { std::cerr << line << std::endl; }, 5,
                            std::chrono::seconds(10));
  route_protobuf_log(&limiter);
}

}  // namespace sph::server
