#include "child_outcome.h"

#include <chrono>
#include <cstring>
#include <stdexcept>

namespace sph::report {

std::string ChildOutcome::describe() const {
  if (timed_out) return "timed out (killed)";
  if (signal != 0)
    return std::string("killed by signal ") + std::to_string(signal) + " (" + strsignal(signal) +
           ")";
  return "exit code " + std::to_string(exit_code);
}

ChildOutcome run_child(const std::vector<std::string>& argv, double timeout_s) {
  if (argv.empty()) throw std::invalid_argument("run_child: empty argument list");
  const auto timeout = std::chrono::duration_cast<proc::Millis>(
      std::chrono::duration<double>(timeout_s));
  const proc::ProgramResult r =
      proc::run_program(argv[0], {argv.begin() + 1, argv.end()}, timeout, proc::Stderr::inherited);
  ChildOutcome out;
  out.output = r.out;
  out.timed_out = r.timed_out;
  out.signal = r.timed_out ? 0 : r.signal;
  if (!r.timed_out && r.signal == 0) out.exit_code = r.exit_code;
  return out;
}

}  // namespace sph::report
