// Server restart: clients carry on when sph-server comes back on the same endpoints. ZeroMQ
// reconnects by itself; these tests check that nothing above it (sphctl watch's timeout, the
// command client's socket rebuild, CURVE keys) gets in the way.
#include <gtest/gtest.h>
#include <signal.h>

#include <condition_variable>
#include <cstdio>
#include <future>
#include <mutex>
#include <sys/wait.h>
#include <sstream>
#include <thread>

#include "../support/temp_dir.h"
#include "client.h"
#include "process.h"
#include "topics.h"

namespace sph::test {
namespace {

using namespace std::chrono_literals;
const std::string kServerBin = SPH_SERVER_BIN;
const std::string kSphctlBin = SPHCTL_BIN;

std::vector<std::string> server_args(const std::string& pub, const std::string& cmd,
                                     std::vector<std::string> extra = {}) {
  std::vector<std::string> args{"--pub",     pub, "--cmd", cmd,
                                "--threads", "1", "--set", "particle_count=300"};
  args.insert(args.end(), extra.begin(), extra.end());
  return args;
}

void stop(ServerProcess& server) {
  server.signal(SIGTERM);
  ASSERT_TRUE(server.wait(5000ms).has_value()) << "sph-server did not stop on SIGTERM";
}

// The "frame N" numbers of sphctl watch's particle lines, in order.
std::vector<long> frame_numbers(const std::string& out) {
  std::vector<long> frames;
  std::istringstream lines(out);
  std::string line;
  while (std::getline(lines, line)) {
    std::istringstream words(line);
    std::string topic, word;
    long frame = -1;
    if (words >> topic >> word >> frame && word == "frame" && topic.starts_with("particles"))
      frames.push_back(frame);
  }
  return frames;
}

// sphctl run through a pipe, its output read line by line as it comes, so that a test can wait
// for what it has printed (run_program returns the output only at the end).
class StreamedProgram {
 public:
  explicit StreamedProgram(const std::string& command) : pipe_(popen(command.c_str(), "r")) {
    if (!pipe_) throw std::runtime_error("popen failed: " + command);
    reader_ = std::thread([this] {
      char buf[4096];
      while (std::fgets(buf, sizeof buf, pipe_)) {
        std::lock_guard lock(mutex_);
        out_ += buf;
        changed_.notify_all();
      }
    });
  }
  ~StreamedProgram() { finish(); }
  // Waits until `pred(output so far)` holds or `timeout` passes; returns whether it held.
  template <class F>
  bool wait_for(F&& pred, std::chrono::milliseconds timeout) {
    std::unique_lock lock(mutex_);
    return changed_.wait_for(lock, timeout, [&] { return pred(out_); });
  }
  // Waits for the program to end: its exit code and everything it printed.
  std::pair<int, std::string> finish() {
    if (reader_.joinable()) reader_.join();
    if (pipe_) {
      const int status = pclose(pipe_);
      pipe_ = nullptr;
      code_ = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    }
    std::lock_guard lock(mutex_);
    return {code_, out_};
  }

 private:
  FILE* pipe_;
  std::thread reader_;
  std::mutex mutex_;
  std::condition_variable changed_;
  std::string out_;
  int code_ = -1;
};

TEST(ServerRestart, SphctlWatchCarriesOn) {
  auto first = std::make_unique<ServerProcess>(
      kServerBin, server_args("tcp://127.0.0.1:*", "tcp://127.0.0.1:*"));
  const std::string pub = first->pub(), cmd = first->cmd();
  // 150 frames at the default 30 Hz: about 5 s of frames, with the restart in the middle. The
  // timeout (the longest gap sphctl accepts) covers the restart.
  StreamedProgram watcher(kSphctlBin + " --pub " + pub + " --timeout 15 watch --frames 150");
  // Stop the first server once sphctl has printed a few of its frames.
  ASSERT_TRUE(watcher.wait_for([](const std::string& out) { return frame_numbers(out).size() >= 5; },
                               20000ms))
      << "sphctl watch printed no frames of the first server";
  stop(*first);
  first.reset();
  std::this_thread::sleep_for(1000ms);  // clients see a dead server for a while
  ServerProcess second(kServerBin, server_args(pub, cmd));

  auto [code, out] = watcher.finish();
  ProgramResult r;
  r.exit_code = code;
  r.out = out;
  ASSERT_EQ(r.exit_code, 0) << r.out;
  const auto frames = frame_numbers(r.out);
  ASSERT_EQ(frames.size(), 150u) << r.out;
  // The new server counts frames from its own start: find where the count falls back.
  std::size_t restart_at = 0;
  for (std::size_t i = 1; i < frames.size(); ++i)
    if (frames[i] < frames[i - 1]) restart_at = i;
  EXPECT_GT(restart_at, 0u) << "no frame of the restarted server was seen:\n" << r.out;
  EXPECT_LT(restart_at, frames.size() - 10) << "too few frames after the restart";
}

TEST(ServerRestart, CurveClientsReconnectWithTheSameKeys) {
  TempDir dir;
  const auto& d = dir.path();
  for (const char* name : {"server", "alice"})
    ASSERT_EQ(run_program(kSphctlBin, {"keygen", name, "--dir", d.string()}).exit_code, 0);
  std::filesystem::create_directories(d / "steer");
  std::filesystem::copy_file(d / "alice.key", d / "steer/alice.key");
  const std::vector<std::string> curve{"--curve-secret", (d / "server.key_secret").string(),
                                       "--allow-steer", (d / "steer").string()};
  auto first = std::make_unique<ServerProcess>(
      kServerBin, server_args("tcp://127.0.0.1:*", "tcp://127.0.0.1:*", curve));
  const std::string pub = first->pub(), cmd = first->cmd();

  zmq::context_t context;
  const net::ClientSecurity keys(
      net::ClientSecurityOptions{(d / "alice.key_secret").string(), (d / "server.key").string()});
  net::Subscriber sub(context, pub, 4, keys);
  sub.subscribe(net::kTopicParticles);
  net::CommandClient client(context, cmd, 1000ms, keys);
  ASSERT_TRUE(client.set({{"gravity", 3}}).ok());
  // Frames for two seconds: the highest frame number the first server reached.
  std::uint64_t last_frame = 0;
  for (auto until = std::chrono::steady_clock::now() + 2s;
       std::chrono::steady_clock::now() < until;)
    if (auto msg = sub.poll(100ms); msg && msg->particles())
      last_frame = std::max<std::uint64_t>(last_frame, msg->particles()->frame());
  ASSERT_GT(last_frame, 0u) << "no frames from the first server";

  stop(*first);
  first.reset();
  EXPECT_EQ(client.get_state().status, net::CommandStatus::no_server);
  ServerProcess second(kServerBin, server_args(pub, cmd, curve));

  // The command client rebuilt its socket after the timeout; the subscriber reconnects by itself.
  bool answered = false;
  for (int attempt = 0; attempt < 10 && !answered; ++attempt) answered = client.get_state().ok();
  EXPECT_TRUE(answered) << "the command client did not reach the restarted server";
  bool fresh_frame = false;
  const auto deadline = std::chrono::steady_clock::now() + 10s;
  while (!fresh_frame && std::chrono::steady_clock::now() < deadline) {
    auto msg = sub.poll(200ms);
    // The restarted server counts its frames from 0 again.
    fresh_frame = msg && msg->particles() && msg->particles()->frame() < last_frame;
  }
  EXPECT_TRUE(fresh_frame) << "no frame from the restarted server";
}

}  // namespace
}  // namespace sph::test
