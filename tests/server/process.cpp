#include "process.h"

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <thread>

namespace sph::test {
namespace {

using Clock = std::chrono::steady_clock;

pid_t spawn(const std::string& path, const std::vector<std::string>& args, int out_fd, int err_fd) {
  std::vector<char*> argv;
  std::string p = path;
  argv.push_back(p.data());
  std::vector<std::string> copy = args;
  for (auto& a : copy) argv.push_back(a.data());
  argv.push_back(nullptr);
  const pid_t pid = fork();
  if (pid == 0) {
    dup2(out_fd, 1);
    dup2(err_fd, 2);
    execv(path.c_str(), argv.data());
    _exit(127);
  }
  return pid;
}

int decode_status(int status) {
  if (WIFEXITED(status)) return WEXITSTATUS(status);
  if (WIFSIGNALED(status)) return 128 + WTERMSIG(status);
  return -1;
}

// Reads what is available from the fds until both close or the deadline passes.
void drain(int out_fd, int err_fd, std::string& out, std::string& err, Clock::time_point until) {
  pollfd fds[2] = {{out_fd, POLLIN, 0}, {err_fd, POLLIN, 0}};
  std::string* sinks[2] = {&out, &err};
  int open = 2;
  char buf[4096];
  while (open > 0) {
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(until - Clock::now());
    if (left.count() <= 0) return;
    if (poll(fds, 2, static_cast<int>(left.count())) <= 0) continue;
    for (int i = 0; i < 2; ++i) {
      if (fds[i].fd < 0 || !(fds[i].revents & (POLLIN | POLLHUP))) continue;
      const ssize_t n = read(fds[i].fd, buf, sizeof buf);
      if (n <= 0) {
        fds[i].fd = -1;
        --open;
      } else {
        sinks[i]->append(buf, static_cast<std::size_t>(n));
      }
    }
  }
}

}  // namespace

ProgramResult run_program(const std::string& path, const std::vector<std::string>& args,
                          std::chrono::milliseconds timeout) {
  int out[2], err[2];
  if (pipe(out) != 0 || pipe(err) != 0) throw std::runtime_error("pipe failed");
  const pid_t pid = spawn(path, args, out[1], err[1]);
  close(out[1]);
  close(err[1]);
  ProgramResult r;
  const auto deadline = Clock::now() + timeout;
  drain(out[0], err[0], r.out, r.err, deadline);
  close(out[0]);
  close(err[0]);
  int status = 0;
  while (Clock::now() < deadline) {
    if (waitpid(pid, &status, WNOHANG) == pid) {
      r.exit_code = decode_status(status);
      return r;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  kill(pid, SIGKILL);
  waitpid(pid, &status, 0);
  r.exit_code = -1;
  return r;
}

ServerProcess::ServerProcess(const std::string& path, const std::vector<std::string>& args) {
  int out[2];
  if (pipe(out) != 0) throw std::runtime_error("pipe failed");
  std::vector<std::string> all;
  for (const char* option : {"--pub", "--cmd"})
    if (std::find(args.begin(), args.end(), option) == args.end())
      all.insert(all.end(), {option, "tcp://127.0.0.1:*"});
  all.insert(all.end(), args.begin(), args.end());
  pid_ = spawn(path, all, out[1], out[1]);
  close(out[1]);
  out_fd_ = out[0];

  // Read until the "listening pub=... cmd=..." line (at most 10 s: the scene is built first).
  std::string text;
  const auto deadline = Clock::now() + std::chrono::seconds(10);
  char buf[1024];
  while (Clock::now() < deadline) {
    const std::size_t at = text.find("listening pub=");
    if (at != std::string::npos && text.find('\n', at) != std::string::npos) {
      std::istringstream line(text.substr(at, text.find('\n', at) - at));
      std::string word;
      while (line >> word) {
        if (word.starts_with("pub=")) pub_ = word.substr(4);
        if (word.starts_with("cmd=")) cmd_ = word.substr(4);
      }
      return;
    }
    pollfd fd{out_fd_, POLLIN, 0};
    if (poll(&fd, 1, 100) <= 0) continue;
    const ssize_t n = read(out_fd_, buf, sizeof buf);
    if (n <= 0) break;
    text.append(buf, static_cast<std::size_t>(n));
  }
  kill(pid_, SIGKILL);
  waitpid(pid_, nullptr, 0);
  reaped_ = true;
  throw std::runtime_error("sph-server did not come up: " + text);
}

ServerProcess::~ServerProcess() {
  if (!reaped_ && pid_ > 0) {
    kill(pid_, SIGKILL);
    waitpid(pid_, nullptr, 0);
  }
  if (out_fd_ >= 0) close(out_fd_);
}

void ServerProcess::signal(int sig) {
  if (!reaped_) kill(pid_, sig);
}

std::optional<int> ServerProcess::wait(std::chrono::milliseconds timeout) {
  const auto deadline = Clock::now() + timeout;
  do {
    int status = 0;
    if (waitpid(pid_, &status, WNOHANG) == pid_) {
      reaped_ = true;
      return decode_status(status);
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  } while (Clock::now() < deadline);
  return std::nullopt;
}

long ServerProcess::resident_kb() const {
  std::ifstream status("/proc/" + std::to_string(pid_) + "/status");
  std::string key;
  while (status >> key) {
    if (key == "VmRSS:") {
      long kb = 0;
      status >> kb;
      return kb;
    }
    status.ignore(1 << 12, '\n');
  }
  return 0;
}

}  // namespace sph::test
