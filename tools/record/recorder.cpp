#include "recorder.h"

#include <iostream>

#include "topics.h"

namespace sph::rec {

Recorder::Recorder(RecorderOptions options)
    : options_(std::move(options)),
      writer_(options_.path, options_.writer),
      start_(std::chrono::steady_clock::now()) {
  if (!options_.log) options_.log = [](const std::string& line) { std::cerr << line << std::endl; };
  stats_.active = true;
  stats_.bytes = writer_.bytes_written();
  thread_ = std::thread([this] { run(); });
}

Recorder::~Recorder() {
  stop();
}

bool Recorder::wants(std::string_view topic) const {
  std::lock_guard lock(mutex_);
  if (!stats_.active) return false;
  return topic == net::kTopicParticlesSpeed || topic == net::kTopicState ||
         (options_.mesh && topic == net::kTopicMesh);
}

void Recorder::push(std::string_view topic, zmq::message_t& body) {
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  std::lock_guard lock(mutex_);
  if (!stats_.active || stopping_) return;
  // A state change must never be lost (a replay would show stale parameters): only frames are
  // dropped when the disk falls behind.
  if (queue_.size() >= options_.max_queue && topic != net::kTopicState) {
    ++stats_.dropped;
    return;
  }
  Item item{std::string(topic), zmq::message_t(), wall};
  item.body.copy(body);  // shares the buffer of a large message (zmq_msg_copy)
  queue_.push_back(std::move(item));
  wake_.notify_one();
}

void Recorder::run() {
  std::unique_lock lock(mutex_);
  while (true) {
    wake_.wait(lock, [&] { return stopping_ || !queue_.empty(); });
    if (queue_.empty() && stopping_) break;
    Item item = std::move(queue_.front());
    queue_.pop_front();
    lock.unlock();
    const auto t0 = std::chrono::steady_clock::now();
    const AppendStatus status = writer_.append(
        item.topic, std::string_view(static_cast<const char*>(item.body.data()), item.body.size()),
        item.wall_time);
    const double ms =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    lock.lock();
    stats_.write_ms_total += ms;
    stats_.bytes = writer_.bytes_written();
    stats_.raw_bytes = writer_.raw_bytes();
    if (status == AppendStatus::ok) {
      ++stats_.records;
      continue;
    }
    stats_.active = false;
    stats_.error = writer_.error();
    queue_.clear();
    const std::string line =
        status == AppendStatus::size_limit
            ? "recording " + options_.path.string() + " ended: " + writer_.error() + " after " +
                  std::to_string(stats_.records) + " records (the file is complete up to there)"
            : "recording " + options_.path.string() + " stopped: " + writer_.error() + " (" +
                  std::to_string(stats_.records) +
                  " records written are readable; the server goes on without recording)";
    lock.unlock();
    options_.log(line);
    lock.lock();
  }
}

void Recorder::stop() {
  {
    std::lock_guard lock(mutex_);
    if (!thread_.joinable()) return;
    stopping_ = true;
    wake_.notify_one();
  }
  thread_.join();
  writer_.close();
  std::lock_guard lock(mutex_);
  stats_.bytes = writer_.bytes_written();
  stats_.active = false;
}

RecorderStats Recorder::stats() const {
  std::lock_guard lock(mutex_);
  return stats_;
}

}  // namespace sph::rec
