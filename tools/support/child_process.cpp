#include "child_process.h"

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <fstream>
#include <iterator>
#include <sstream>
#include <stdexcept>
#include <thread>

extern char** environ;

namespace sph::proc {
namespace {

using Clock = std::chrono::steady_clock;

std::runtime_error system_error(const std::string& what) {
  return std::runtime_error(what + ": " + std::strerror(errno));
}

Millis left_until(Clock::time_point deadline) {
  return std::max(Millis(0), std::chrono::duration_cast<Millis>(deadline - Clock::now()));
}

}  // namespace

ChildProcess::ChildProcess(const std::string& path, const std::vector<std::string>& args,
                           ChildOptions options)
    : log_file_(options.log_file) {
  // Everything the child needs is prepared before fork: after it, only async-signal-safe calls.
  std::vector<std::string> argv_store{path};
  argv_store.insert(argv_store.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (auto& a : argv_store) argv.push_back(a.data());
  argv.push_back(nullptr);
  std::vector<std::string> env_store;
  for (char** e = environ; *e; ++e) {
    const std::string entry(*e);
    if (!options.env.count(entry.substr(0, entry.find('=')))) env_store.push_back(entry);
  }
  for (const auto& [k, v] : options.env) env_store.push_back(k + "=" + v);
  std::vector<char*> envp;
  for (auto& e : env_store) envp.push_back(e.data());
  envp.push_back(nullptr);

  int out[2] = {-1, -1}, err[2] = {-1, -1};
  if (log_file_) {
    out[1] = ::open(log_file_->c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
    if (out[1] < 0) throw system_error("cannot create " + log_file_->string());
  } else if (pipe2(out, O_CLOEXEC) != 0) {
    throw system_error("pipe");
  }
  if (options.stderr_to == Stderr::separate && pipe2(err, O_CLOEXEC) != 0) {
    ::close(out[1]);
    if (out[0] >= 0) ::close(out[0]);
    throw system_error("pipe");
  }
  const int err_target = options.stderr_to == Stderr::merged     ? out[1]
                         : options.stderr_to == Stderr::separate ? err[1]
                                                                 : -1;
  pid_ = ::fork();
  if (pid_ == 0) {
    ::dup2(out[1], STDOUT_FILENO);
    if (err_target >= 0) ::dup2(err_target, STDERR_FILENO);
    ::execve(path.c_str(), argv.data(), envp.data());
    ::_exit(127);
  }
  const int fork_errno = errno;
  ::close(out[1]);
  if (err[1] >= 0) ::close(err[1]);
  out_fd_ = out[0];
  err_fd_ = err[0];
  if (pid_ < 0) {
    errno = fork_errno;
    throw system_error("fork");
  }
  for (int fd : {out_fd_, err_fd_})
    if (fd >= 0) ::fcntl(fd, F_SETFL, O_NONBLOCK);
}

ChildProcess::~ChildProcess() {
  kill_now();
  for (int fd : {out_fd_, err_fd_})
    if (fd >= 0) ::close(fd);
}

void ChildProcess::reap(int status) {
  if (WIFEXITED(status)) {
    exit_code_ = WEXITSTATUS(status);
  } else if (WIFSIGNALED(status)) {
    term_signal_ = WTERMSIG(status);
    exit_code_ = 128 + term_signal_;
  } else {
    exit_code_ = -1;
  }
}

void ChildProcess::kill_now() {
  if (exit_code_ || pid_ <= 0) return;
  ::kill(pid_, SIGKILL);  // our own child, by its id
  int status = 0;
  while (::waitpid(pid_, &status, 0) < 0 && errno == EINTR) {
  }
  reap(status);
}

void ChildProcess::signal(int sig) {
  if (!exit_code_ && pid_ > 0) ::kill(pid_, sig);
}

bool ChildProcess::alive() {
  if (exit_code_ || pid_ <= 0) return false;
  int status = 0;
  if (::waitpid(pid_, &status, WNOHANG) == pid_) {
    reap(status);
    return false;
  }
  return true;
}

bool ChildProcess::read_some(Millis timeout) {
  if (log_file_) {
    // A log file is never full: read it afresh, and wait as a pipe would for news.
    std::ifstream in(*log_file_, std::ios::binary);
    std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    const bool more = text.size() > output_.size();
    output_ = std::move(text);
    if (!more && timeout.count() > 0) std::this_thread::sleep_for(std::min(timeout, Millis(50)));
    return more;
  }
  pollfd fds[2] = {{out_fd_, POLLIN, 0}, {err_fd_, POLLIN, 0}};
  if (out_fd_ < 0 && err_fd_ < 0) return false;
  if (::poll(fds, 2, static_cast<int>(timeout.count())) <= 0) return false;
  bool got = false;
  std::string* sinks[2] = {&output_, &error_};
  int* owners[2] = {&out_fd_, &err_fd_};
  char buffer[4096];
  for (int i = 0; i < 2; ++i) {
    if (fds[i].fd < 0 || !(fds[i].revents & (POLLIN | POLLHUP | POLLERR))) continue;
    const ssize_t n = ::read(fds[i].fd, buffer, sizeof buffer);
    if (n > 0) {
      sinks[i]->append(buffer, static_cast<std::size_t>(n));
      got = true;
    } else if (n == 0 || (errno != EINTR && errno != EAGAIN)) {
      // End of output: the program closed it (usually by ending).
      ::close(fds[i].fd);
      *owners[i] = -1;
    }
  }
  return got;
}

std::optional<std::string> ChildProcess::wait_for_line(const std::string& prefix, Millis timeout) {
  const auto deadline = Clock::now() + timeout;
  while (true) {
    // Look through the complete lines not yet scanned.
    std::size_t end;
    while ((end = output_.find('\n', scanned_)) != std::string::npos) {
      std::string line = output_.substr(scanned_, end - scanned_);
      scanned_ = end + 1;
      if (line.starts_with(prefix)) return line;
    }
    const Millis left = left_until(deadline);
    if (left.count() <= 0) return std::nullopt;
    if (log_file_ ? !alive() && !read_some(Millis(0)) : out_fd_ < 0) return std::nullopt;
    read_some(std::min(left, Millis(100)));
  }
}

std::optional<int> ChildProcess::wait(Millis timeout) {
  const auto deadline = Clock::now() + timeout;
  while (true) {
    // Keep the pipes drained so a chatty child never blocks on a full pipe.
    while (read_some(Millis(0))) {
    }
    if (!alive()) {
      while (read_some(Millis(0))) {
      }
      return exit_code_;
    }
    if (Clock::now() >= deadline) return std::nullopt;
    if (log_file_ || (out_fd_ < 0 && err_fd_ < 0))
      std::this_thread::sleep_for(std::min(left_until(deadline), Millis(5)));
    else
      read_some(std::min(left_until(deadline), Millis(20)));
  }
}

const std::string& ChildProcess::output() {
  while (read_some(Millis(0))) {
  }
  return output_;
}

const std::string& ChildProcess::error_output() {
  while (read_some(Millis(0))) {
  }
  return error_;
}

long ChildProcess::resident_kb() const {
  if (exit_code_ || pid_ <= 0) return 0;
  std::ifstream status("/proc/" + std::to_string(pid_) + "/status");
  for (std::string line; std::getline(status, line);)
    if (line.starts_with("VmRSS:")) return std::stol(line.substr(6));
  return 0;
}

double ChildProcess::cpu_seconds() const {
  if (exit_code_ || pid_ <= 0) return 0;
  std::ifstream in("/proc/" + std::to_string(pid_) + "/stat");
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  // Fields after the command name (which may hold spaces, so start after its closing ')'):
  // state is field 3; utime and stime are fields 14 and 15, in clock ticks (proc(5)).
  const auto close = text.rfind(')');
  if (close == std::string::npos) return 0;
  std::istringstream fields(text.substr(close + 2));
  std::string field;
  double ticks = 0;
  for (int i = 3; i <= 15 && fields >> field; ++i)
    if (i >= 14) ticks += std::stod(field);
  return ticks / static_cast<double>(::sysconf(_SC_CLK_TCK));
}

ProgramResult run_program(const std::string& path, const std::vector<std::string>& args,
                          Millis timeout, Stderr stderr_to) {
  ChildProcess child(path, args, ChildOptions{.stderr_to = stderr_to});
  ProgramResult r;
  if (const auto code = child.wait(timeout)) {
    r.exit_code = *code;
    r.signal = child.term_signal();
  } else {
    child.kill_now();
    r.timed_out = true;
  }
  r.out = child.output();
  r.err = child.error_output();
  return r;
}

std::optional<ServerEndpoints> parse_listening_line(const std::string& line) {
  const auto field = [&](const std::string& key) -> std::string {
    const std::size_t at = line.find(key);
    if (at == std::string::npos) return {};
    const std::size_t start = at + key.size();
    return line.substr(start, line.find(' ', start) - start);
  };
  ServerEndpoints out{field("pub="), field("cmd=")};
  if (out.pub.empty() || out.cmd.empty()) return std::nullopt;
  return out;
}

std::vector<std::string> with_loopback_endpoints(const std::vector<std::string>& args) {
  std::vector<std::string> all;
  for (const char* option : {"--pub", "--cmd"})
    if (std::find(args.begin(), args.end(), option) == args.end())
      all.insert(all.end(), {option, "tcp://127.0.0.1:*"});
  all.insert(all.end(), args.begin(), args.end());
  return all;
}

ServerProcess::ServerProcess(const std::string& path, const std::vector<std::string>& args,
                             ChildOptions options, Millis startup)
    : child_(path, with_loopback_endpoints(args), std::move(options)) {
  const auto line = child_.wait_for_line("listening pub=", startup);
  const auto endpoints = line ? parse_listening_line(*line) : std::nullopt;
  if (!endpoints) {
    child_.kill_now();
    throw std::runtime_error("sph-server did not come up (" + path + "):\n" + child_.output());
  }
  endpoints_ = *endpoints;
}

std::optional<int> ServerProcess::terminate(Millis timeout) {
  if (!child_.alive()) return child_.wait(Millis(0));
  child_.signal(SIGTERM);
  return child_.wait(timeout);
}

std::string self_executable() {
  return std::filesystem::read_symlink("/proc/self/exe").string();
}

}  // namespace sph::proc
