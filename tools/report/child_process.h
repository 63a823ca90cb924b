// Runs a program as a child process with a time limit and captures its standard output, so that
// a case that crashes or hangs is reported as such instead of taking the report down with it.
#pragma once

#include <string>
#include <vector>

namespace sph::report {

struct ChildOutcome {
  std::string output;  // the child's standard output
  int exit_code = -1;  // when it exited normally
  int signal = 0;      // when a signal ended it (SIGKILL after a timeout)
  bool timed_out = false;
  bool ok() const { return !timed_out && signal == 0 && exit_code == 0; }
  std::string describe() const;  // "exit code 3", "killed by signal 11", "timed out after ..."
};

// argv[0] is the program's path. Throws std::runtime_error when it cannot be started.
ChildOutcome run_child(const std::vector<std::string>& argv, double timeout_s);

// The path of the running executable (/proc/self/exe resolved).
std::string self_executable();

}  // namespace sph::report
