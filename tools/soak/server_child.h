// sph-server as a child process of the soak program: started on ephemeral loopback ports with its
// output going to a log file (so a chatty server can never block on a full pipe), watched for
// being alive, and measured for resident memory.
#pragma once

#include <sys/types.h>

#include <chrono>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace sph::soak {

class ServerChild {
 public:
  // Starts `binary` with `args` plus loopback ephemeral --pub/--cmd, waits (up to `startup`) for
  // its "listening" line. Throws std::runtime_error with the log's text when it does not come up.
  ServerChild(const std::string& binary, const std::vector<std::string>& args,
              const std::filesystem::path& log_file,
              std::chrono::seconds startup = std::chrono::seconds(20));
  ~ServerChild();  // SIGKILL if still running
  ServerChild(const ServerChild&) = delete;
  ServerChild& operator=(const ServerChild&) = delete;

  const std::string& pub() const { return pub_; }
  const std::string& cmd() const { return cmd_; }
  pid_t pid() const { return pid_; }

  // False once the process has ended (then exit_status() says how).
  bool alive();
  std::optional<int> exit_status() const { return exit_status_; }
  // SIGTERM, then waits up to `timeout`; the exit status (128 + signal when killed by one).
  std::optional<int> terminate(std::chrono::milliseconds timeout);

  // VmRSS from /proc/PID/status in kB; 0 when the process is gone.
  long resident_kb() const;
  // User + system CPU time of the whole process so far, s (from /proc/PID/stat); 0 when gone.
  double cpu_seconds() const;
  std::string log_text() const;

 private:
  pid_t pid_ = -1;
  std::optional<int> exit_status_;
  std::filesystem::path log_file_;
  std::string pub_, cmd_;
};

}  // namespace sph::soak
