// Commands without stalling the picture: the command client (common/client.h) waits for each reply
// up to its timeout, which would freeze the render loop whenever the server is away. This worker
// owns the client on its own thread (the socket never leaves it) and hands finished commands back
// to the render thread, which polls them once a frame.
#pragma once

#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <mutex>
#include <string>
#include <thread>
#include <vector>
#include <zmq.hpp>

#include "client.h"

namespace sph::viewer {

// Why a command was sent, so that its reply reaches the right place.
enum class CommandPurpose { get_state, set, restart, pause, resume, move_body };

struct FinishedCommand {
  CommandPurpose purpose;
  std::string parameter;  // for set: the slider's parameter
  net::CommandResult result;
};

class CommandWorker {
 public:
  using Millis = std::chrono::milliseconds;

  // `context` must outlive the worker. No server needs to be up.
  // `security`: CURVE keys for the command socket (default: none).
  CommandWorker(zmq::context_t& context, std::string endpoint, Millis timeout,
                net::ClientSecurity security = {});
  ~CommandWorker();
  CommandWorker(const CommandWorker&) = delete;
  CommandWorker& operator=(const CommandWorker&) = delete;

  // Queues a command; commands are sent one at a time in the order submitted.
  void submit(CommandPurpose purpose, sph::v1::Command command, std::string parameter = {});
  // Commands whose reply (or timeout) came in since the last call, oldest first.
  std::vector<FinishedCommand> take_finished();
  // Submitted and not yet taken back with take_finished.
  std::size_t outstanding() const;
  // Outstanding commands with this purpose (so a heartbeat is not queued twice).
  std::size_t outstanding(CommandPurpose purpose) const;

 private:
  struct Job {
    CommandPurpose purpose;
    sph::v1::Command command;
    std::string parameter;
  };
  void run(zmq::context_t& context, std::string endpoint, Millis timeout,
           const net::ClientSecurity& security);

  mutable std::mutex mutex_;
  std::condition_variable wake_;
  std::deque<Job> queue_;
  std::vector<FinishedCommand> finished_;
  std::vector<CommandPurpose> in_flight_;  // submitted, not yet taken back
  bool stopping_ = false;
  std::thread thread_;
};

}  // namespace sph::viewer
