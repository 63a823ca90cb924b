// Test helper: runs a real binary (sph-server, sph-viewer) as a child process with its output
// captured, so end-to-end tests can wait for a line it prints, for its exit, or kill it.
#pragma once

#include <sys/types.h>

#include <chrono>
#include <map>
#include <optional>
#include <string>
#include <vector>

namespace sph::test {

class ChildProcess {
 public:
  using Millis = std::chrono::milliseconds;

  // Starts `path` with `args`; `env` entries are added to (or replace in) the environment.
  // Throws std::runtime_error when the program cannot be started.
  ChildProcess(const std::string& path, const std::vector<std::string>& args,
               const std::map<std::string, std::string>& env = {});
  ~ChildProcess();  // SIGKILL if still running
  ChildProcess(const ChildProcess&) = delete;
  ChildProcess& operator=(const ChildProcess&) = delete;

  // The first line of output (stdout and stderr together) starting with `prefix`, waiting at
  // most `timeout`; nullopt if the program ended or the time ran out first.
  std::optional<std::string> wait_for_line(const std::string& prefix, Millis timeout);
  // The exit code once the program ended within `timeout` (128 + N when killed by signal N),
  // nullopt when it still runs.
  std::optional<int> wait(Millis timeout);
  void kill_now();
  // Everything it printed so far.
  const std::string& output();

 private:
  bool read_some(Millis timeout);

  pid_t pid_ = -1;
  int out_fd_ = -1;
  std::optional<int> exit_code_;
  std::string output_;
  std::size_t scanned_ = 0;
};

// "listening pub=EP cmd=EP ..." as sph-server prints it once bound.
struct ServerEndpoints {
  std::string pub;
  std::string cmd;
};
std::optional<ServerEndpoints> parse_listening_line(const std::string& line);

}  // namespace sph::test
