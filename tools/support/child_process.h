// Runs a program as a child process: output captured through a pipe (stdout and stderr merged or
// apart) or written to a log file, waited for with a time limit, signalled, measured (/proc).
// ServerProcess adds sph-server's start-up handshake: ephemeral loopback endpoints and the
// "listening pub=EP cmd=EP" line it prints once bound.
//
// Only our own children are ever signalled, by their process id.
#pragma once

#include <sys/types.h>

#include <chrono>
#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <vector>

namespace sph::proc {

using Millis = std::chrono::milliseconds;

// Where the child's standard error goes.
enum class Stderr {
  merged,     // into the same pipe (or log file) as standard output
  separate,   // a pipe of its own (error_output())
  inherited,  // the parent's standard error
};

struct ChildOptions {
  std::map<std::string, std::string> env;       // added to (or replacing in) the environment
  Stderr stderr_to = Stderr::merged;
  std::optional<std::filesystem::path> log_file;  // output into this file instead of a pipe
};

class ChildProcess {
 public:
  // Starts `path` with `args`. Throws std::runtime_error when the pipe, log file or fork fails
  // (an exec failure shows as exit code 127).
  ChildProcess(const std::string& path, const std::vector<std::string>& args,
               ChildOptions options = {});
  ~ChildProcess();  // SIGKILL if still running
  ChildProcess(const ChildProcess&) = delete;
  ChildProcess& operator=(const ChildProcess&) = delete;

  pid_t pid() const { return pid_; }

  // The first line of output not yet scanned that starts with `prefix`, waiting at most
  // `timeout`; nullopt if the program ended or the time ran out first.
  std::optional<std::string> wait_for_line(const std::string& prefix, Millis timeout);
  // The exit code once the program ended within `timeout` (128 + N when a signal N ended it),
  // nullopt while it still runs. The pipes are kept drained meanwhile.
  std::optional<int> wait(Millis timeout);
  // False once the program has ended (then wait(0) gives its code).
  bool alive();
  // The signal that ended it, 0 when it exited normally or still runs.
  int term_signal() const { return term_signal_; }

  void signal(int sig);  // to this child only, while it runs
  void kill_now();       // SIGKILL and reap

  // Everything printed so far (the log file's text with a log file).
  const std::string& output();
  // Standard error so far, with Stderr::separate.
  const std::string& error_output();

  // VmRSS in kB and user + system CPU time in s, from /proc; 0 once it is gone.
  long resident_kb() const;
  double cpu_seconds() const;

 private:
  bool read_some(Millis timeout);
  void reap(int status);

  pid_t pid_ = -1;
  int out_fd_ = -1, err_fd_ = -1;
  std::optional<std::filesystem::path> log_file_;
  std::optional<int> exit_code_;
  int term_signal_ = 0;
  std::string output_, error_;
  std::size_t scanned_ = 0;
};

// A program run to completion (or killed at the time limit).
struct ProgramResult {
  int exit_code = -1;  // -1: did not end within the timeout (it was killed); 128 + N by signal N
  int signal = 0;      // the signal that ended it (not counting our SIGKILL at the timeout)
  bool timed_out = false;
  std::string out, err;  // err stays empty with Stderr::merged / inherited
};
ProgramResult run_program(const std::string& path, const std::vector<std::string>& args,
                          Millis timeout = Millis(20000), Stderr stderr_to = Stderr::separate);

// "listening pub=EP cmd=EP ..." as sph-server prints it once bound.
struct ServerEndpoints {
  std::string pub;
  std::string cmd;
};
std::optional<ServerEndpoints> parse_listening_line(const std::string& line);

// `args` with --pub/--cmd tcp://127.0.0.1:* put first where they are not given.
std::vector<std::string> with_loopback_endpoints(const std::vector<std::string>& args);

// sph-server (or any program that prints the listening line) started on ephemeral loopback ports
// unless `args` name endpoints, and waited for until it is bound.
class ServerProcess {
 public:
  // Throws std::runtime_error with the server's output when it does not come up within `startup`.
  ServerProcess(const std::string& path, const std::vector<std::string>& args,
                ChildOptions options = {}, Millis startup = Millis(10000));

  const std::string& pub() const { return endpoints_.pub; }
  const std::string& cmd() const { return endpoints_.cmd; }
  pid_t pid() const { return child_.pid(); }
  ChildProcess& process() { return child_; }

  void signal(int sig) { child_.signal(sig); }
  std::optional<int> wait(Millis timeout) { return child_.wait(timeout); }
  bool alive() { return child_.alive(); }
  // SIGTERM, then up to `timeout` for it to end; its exit code, nullopt when it did not stop.
  std::optional<int> terminate(Millis timeout);
  long resident_kb() const { return child_.resident_kb(); }
  double cpu_seconds() const { return child_.cpu_seconds(); }

 private:
  ChildProcess child_;
  ServerEndpoints endpoints_;
};

// The path of the running executable (/proc/self/exe resolved).
std::string self_executable();

}  // namespace sph::proc
