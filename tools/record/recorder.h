// A recording written on its own thread: the publisher hands each message over (a reference to
// the ZeroMQ message, no copy of the bytes) and never waits for the disk. When the disk falls
// behind, messages beyond a small queue are dropped and counted; when a write fails (disk full,
// the file system went away) or the size limit is reached, the recording ends with a log line
// naming why, and the publisher goes on as before. sph-server --record uses it
// (server/net_loop.cpp); tests/recording/recorder_test.cpp guards the failure paths.
#pragma once

#include <condition_variable>
#include <cstdint>
#include <deque>
#include <functional>
#include <mutex>
#include <string>
#include <string_view>
#include <thread>
#include <zmq.hpp>

#include "recording.h"

namespace sph::rec {

struct RecorderOptions {
  std::filesystem::path path;
  WriterOptions writer;
  bool mesh = false;          // record mesh frames too (the server then builds them)
  std::size_t max_queue = 8;  // messages waiting for the disk before new ones are dropped
  // Where the recorder reports its end (or failure); default: standard error.
  std::function<void(const std::string&)> log;
};

struct RecorderStats {
  std::uint64_t records = 0;       // written
  std::uint64_t dropped = 0;       // not written: the queue was full
  std::uint64_t bytes = 0;         // file size so far
  std::uint64_t raw_bytes = 0;     // bodies before compression
  double write_ms_total = 0;       // time spent compressing and writing
  bool active = false;             // still recording
  std::string error;               // why it stopped, when it did
};

class Recorder {
 public:
  // Creates the file (throws RecordingError naming the path and the reason) and starts the thread.
  explicit Recorder(RecorderOptions options);
  ~Recorder();  // stop()
  Recorder(const Recorder&) = delete;
  Recorder& operator=(const Recorder&) = delete;

  // The topics it records: particle frames with speed (a superset of the plain ones), state, and
  // meshes when asked. False for everything once the recording has ended.
  bool wants(std::string_view topic) const;
  bool wants_mesh() const { return options_.mesh; }

  // Queues one message (non-blocking). `body` is shared with the caller's message, not copied.
  void push(std::string_view topic, zmq::message_t& body);

  // Writes what is queued, the index and the trailer; joins the thread. Safe to call twice.
  void stop();

  RecorderStats stats() const;

 private:
  struct Item {
    std::string topic;
    zmq::message_t body;
    double wall_time;
  };
  void run();

  RecorderOptions options_;
  RecordingWriter writer_;
  std::chrono::steady_clock::time_point start_;
  mutable std::mutex mutex_;
  std::condition_variable wake_;
  std::deque<Item> queue_;
  bool stopping_ = false;
  RecorderStats stats_;
  std::thread thread_;
};

}  // namespace sph::rec
