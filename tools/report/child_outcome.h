// A report case run as a child process with a time limit (tools/support/child_process.h), so that
// a case that crashes or hangs is reported as such instead of taking the report down with it.
#pragma once

#include <string>
#include <vector>

#include "child_process.h"

namespace sph::report {

struct ChildOutcome {
  std::string output;  // the child's standard output (its standard error is the report's)
  int exit_code = -1;  // when it exited normally
  int signal = 0;      // when a signal ended it (not our SIGKILL at the timeout)
  bool timed_out = false;
  bool ok() const { return !timed_out && signal == 0 && exit_code == 0; }
  std::string describe() const;  // "exit code 3", "killed by signal 11", "timed out (killed)"
};

// argv[0] is the program's path. Throws std::invalid_argument on an empty list and
// std::runtime_error when it cannot be started.
ChildOutcome run_child(const std::vector<std::string>& argv, double timeout_s);

using proc::self_executable;

}  // namespace sph::report
