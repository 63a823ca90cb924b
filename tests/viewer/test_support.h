// Shared by the viewer's end-to-end tests: a real sph-server on ephemeral loopback ports (or on
// given endpoints, to restart one in place), temporary folders, and a wait loop.
#pragma once

#include <chrono>
#include <filesystem>
#include <functional>
#include <memory>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "../support/temp_dir.h"
#include "child_process.h"

namespace sph::test {

using proc::ChildOptions;
using proc::ChildProcess;
using proc::ServerEndpoints;

struct RunningServer {
  std::unique_ptr<proc::ServerProcess> process;
  ServerEndpoints endpoints;
};

// Starts sph-server with `args` on the given endpoints ("tcp://127.0.0.1:*" picks free ports)
// and waits for its "listening" line.
inline RunningServer start_server(const std::vector<std::string>& args,
                                  const std::string& pub = "tcp://127.0.0.1:*",
                                  const std::string& cmd = "tcp://127.0.0.1:*") {
  std::vector<std::string> all{"--pub", pub, "--cmd", cmd};
  all.insert(all.end(), args.begin(), args.end());
  RunningServer s;
  s.process = std::make_unique<proc::ServerProcess>(SPH_SERVER_BIN, all, ChildOptions{},
                                                    std::chrono::seconds(20));
  s.endpoints = {s.process->pub(), s.process->cmd()};
  return s;
}

// The test scene: a block of fluid in the lower half of a unit box.
inline std::string test_scene() {
  return std::string(SPH_VIEWER_TEST_DIR) + "/resting_block.json";
}

// Still water over the whole floor of a 0.6 m box, 0.3 m deep (bodies dragged into it).
inline std::string pool_scene() {
  return std::string(SPH_VIEWER_TEST_DIR) + "/still_pool.json";
}

// Runs `step` until `done` holds or `timeout` passes; returns whether it held.
inline bool eventually(const std::function<bool()>& done, std::chrono::milliseconds timeout,
                       const std::function<void()>& step = {}) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (std::chrono::steady_clock::now() < deadline) {
    if (step) step();
    if (done()) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  if (step) step();
  return done();
}

}  // namespace sph::test
