// Test helpers: run the real binaries as child processes. ServerProcess starts sph-server on
// ephemeral loopback ports and reads back the endpoints it prints; run_program runs sphctl (or any
// program) to completion and captures its output and exit code.
#pragma once

#include <sys/types.h>

#include <chrono>
#include <optional>
#include <string>
#include <vector>

namespace sph::test {

struct ProgramResult {
  int exit_code = -1;  // -1: did not end within the timeout (it was killed)
  std::string out, err;
};

ProgramResult run_program(const std::string& path, const std::vector<std::string>& args,
                          std::chrono::milliseconds timeout = std::chrono::milliseconds(20000));

class ServerProcess {
 public:
  // Starts `path` with `args` (plus `--pub tcp://127.0.0.1:*` / `--cmd tcp://127.0.0.1:*` unless
  // given), and waits
  // for its "listening" line. Throws std::runtime_error with the server's output when it does not
  // come up.
  ServerProcess(const std::string& path, const std::vector<std::string>& args);
  ~ServerProcess();  // SIGKILL if still running
  ServerProcess(const ServerProcess&) = delete;
  ServerProcess& operator=(const ServerProcess&) = delete;

  const std::string& pub() const { return pub_; }
  const std::string& cmd() const { return cmd_; }
  pid_t pid() const { return pid_; }

  void signal(int sig);
  // The exit code once the process ended within `timeout`, nullopt otherwise (then it still runs).
  // A process ended by a signal reports 128 + the signal number.
  std::optional<int> wait(std::chrono::milliseconds timeout);
  // Resident memory in kB (from /proc), 0 when unknown.
  long resident_kb() const;

 private:
  pid_t pid_ = -1;
  int out_fd_ = -1;
  bool reaped_ = false;
  std::string pub_, cmd_;
};

}  // namespace sph::test
