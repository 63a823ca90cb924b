#include "command_worker.h"

#include <algorithm>
#include <utility>

namespace sph::viewer {

CommandWorker::CommandWorker(zmq::context_t& context, std::string endpoint, Millis timeout,
                             net::ClientSecurity security)
    : thread_([this, &context, endpoint = std::move(endpoint), timeout,
               security = std::move(security)]() mutable {
        run(context, std::move(endpoint), timeout, security);
      }) {}

CommandWorker::~CommandWorker() {
  {
    std::lock_guard lock(mutex_);
    stopping_ = true;
  }
  wake_.notify_all();
  // A command in progress ends at its timeout at the latest.
  thread_.join();
}

void CommandWorker::submit(CommandPurpose purpose, sph::v1::Command command,
                           std::string parameter) {
  {
    std::lock_guard lock(mutex_);
    queue_.push_back(Job{purpose, std::move(command), std::move(parameter)});
    in_flight_.push_back(purpose);
  }
  wake_.notify_one();
}

std::vector<FinishedCommand> CommandWorker::take_finished() {
  std::lock_guard lock(mutex_);
  std::vector<FinishedCommand> out = std::move(finished_);
  finished_.clear();
  for (const auto& f : out) {
    auto it = std::find(in_flight_.begin(), in_flight_.end(), f.purpose);
    if (it != in_flight_.end()) in_flight_.erase(it);
  }
  return out;
}

std::size_t CommandWorker::outstanding() const {
  std::lock_guard lock(mutex_);
  return in_flight_.size();
}

std::size_t CommandWorker::outstanding(CommandPurpose purpose) const {
  std::lock_guard lock(mutex_);
  return static_cast<std::size_t>(std::count(in_flight_.begin(), in_flight_.end(), purpose));
}

void CommandWorker::run(zmq::context_t& context, std::string endpoint, Millis timeout,
                        const net::ClientSecurity& security) {
  // Created here so the socket is used by this thread only.
  net::CommandClient client(context, std::move(endpoint), timeout, security);
  while (true) {
    Job job;
    {
      std::unique_lock lock(mutex_);
      wake_.wait(lock, [this] { return stopping_ || !queue_.empty(); });
      if (stopping_) return;
      job = std::move(queue_.front());
      queue_.pop_front();
    }
    net::CommandResult result = client.send(std::move(job.command));
    std::lock_guard lock(mutex_);
    finished_.push_back(FinishedCommand{job.purpose, std::move(job.parameter), std::move(result)});
  }
}

}  // namespace sph::viewer
