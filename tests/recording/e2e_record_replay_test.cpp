// Recording and replay with the real binaries: sph-server --record (also when the file cannot be
// written, and when the server is killed mid-run), sphctl record, and sph-replay serving the
// recording to the shared client classes and to sphctl as a server would.
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <csignal>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <thread>

#include "commands.h"
#include "e2e_util.h"
#include "recording.h"

namespace sph::test {
namespace {

namespace fs = std::filesystem;
const std::string kReplayBin = SPH_REPLAY_BIN;

fs::path temp_dir() {
  const fs::path dir = fs::temp_directory_path() / ("sph_rec_e2e_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  return dir;
}

std::string slurp(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

// The server with its standard error going to `log` (ServerProcess reads only the listening line).
// The log starts empty: the folder is named by the process id, so a repeated test (or a process
// that got the id of an earlier run's) found the last server's "size limit" at once and read the
// recording while the new server was still writing it.
std::unique_ptr<ServerProcess> server_logging_to(const fs::path& log,
                                                 std::vector<std::string> args) {
  fs::remove(log);
  const fs::path script = temp_dir() / ("server_" + log.filename().string() + ".sh");
  {
    std::ofstream out(script);
    out << "#!/bin/sh\nexec '" << kServerBin << "' \"$@\" 2>>'" << log.string() << "'\n";
  }
  ::chmod(script.c_str(), 0755);
  return std::make_unique<ServerProcess>(script.string(), args);
}

bool wait_until(const std::function<bool()>& pred, Millis timeout = Millis(8000)) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (std::chrono::steady_clock::now() < deadline) {
    if (pred()) return true;
    std::this_thread::sleep_for(Millis(50));
  }
  return pred();
}

// Records `seconds` of a small server into `file` and stops it with SIGINT.
void record_server(const fs::path& file, std::vector<std::string> extra, double seconds = 1.5) {
  std::vector<std::string> args{"--record", file.string()};
  args.insert(args.end(), extra.begin(), extra.end());
  ServerProcess server(kServerBin, small_server(args));
  std::this_thread::sleep_for(Millis(static_cast<long>(seconds * 1000)));
  server.signal(SIGINT);
  ASSERT_EQ(server.wait(Millis(10000)), std::optional<int>(0));
}

std::size_t count_topic(const rec::RecordingReader& r, std::string_view topic) {
  std::size_t n = 0;
  for (const auto& rec : r.records()) n += rec.topic == topic;
  return n;
}

TEST(ServerRecord, WritesStateFirstThenFramesWithSpeedAndAnIndex) {
  const fs::path file = temp_dir() / "server.sphrec";
  record_server(file, {"--record-mesh"});
  const rec::RecordingReader r(file);
  EXPECT_TRUE(r.complete());
  ASSERT_GE(r.records().size(), 3u);
  EXPECT_EQ(r.records()[0].topic, net::kTopicState);
  v1::State state;
  ASSERT_TRUE(state.ParseFromString(r.read(0)));
  EXPECT_GT(state.particle_count(), 0u);
  EXPECT_GE(count_topic(r, net::kTopicParticlesSpeed), 5u);
  EXPECT_EQ(count_topic(r, net::kTopicParticles), 0u);  // speed frames carry the positions too
  EXPECT_GE(count_topic(r, net::kTopicMesh), 1u);
  std::uint64_t last_frame = 0;
  for (std::size_t i = 0; i < r.records().size(); ++i) {
    if (r.records()[i].topic != net::kTopicParticlesSpeed) continue;
    v1::ParticleFrame f;
    ASSERT_TRUE(f.ParseFromString(r.read(i)));
    EXPECT_EQ(f.particle_count(), state.particle_count());
    EXPECT_EQ(f.speed().size(), f.particle_count() * 4);
    EXPECT_EQ(f.frame(), r.records()[i].frame);  // the index agrees with the body
    EXPECT_GE(f.frame(), last_frame);
    last_frame = f.frame();
  }
  EXPECT_GT(last_frame, 0u);
}

TEST(ServerRecord, ZstdRecordingReadsBackTheSameMessages) {
  const fs::path file = temp_dir() / "server_zstd.sphrec";
  record_server(file, {"--record-zstd", "3", "--paused"}, 1.0);
  const rec::RecordingReader r(file);
  EXPECT_TRUE(r.compressed());
  ASSERT_GE(count_topic(r, net::kTopicParticlesSpeed), 2u);
  // Paused: every frame is the same fluid, so every body decompresses to the first one's arrays.
  std::string first;
  for (std::size_t i = 0; i < r.records().size(); ++i) {
    if (r.records()[i].topic != net::kTopicParticlesSpeed) continue;
    v1::ParticleFrame f;
    ASSERT_TRUE(f.ParseFromString(r.read(i)));
    if (first.empty())
      first = f.positions();
    else
      EXPECT_EQ(f.positions(), first);
  }
}

TEST(ServerRecord, UnwritablePathIsReportedAndTheServerServes) {
  const fs::path log = temp_dir() / "unwritable.log";
  auto server = server_logging_to(log, small_server({"--record", "/nonexistent-folder/x.sphrec"}));
  zmq::context_t ctx;
  net::CommandClient client(ctx, server->cmd());
  EXPECT_TRUE(client.get_state().ok());
  net::Subscriber sub(ctx, server->pub());
  sub.subscribe(net::kTopicParticles);
  EXPECT_TRUE(wait_for_frame(sub));
  const std::string text = slurp(log);
  EXPECT_NE(text.find("not recording: cannot create /nonexistent-folder/x.sphrec: No such file"),
            std::string::npos)
      << text;
}

TEST(ServerRecord, FullDiskIsReportedAndTheServerServes) {
  const fs::path log = temp_dir() / "full.log";
  auto server = server_logging_to(log, small_server({"--record", "/dev/full"}));
  zmq::context_t ctx;
  net::CommandClient client(ctx, server->cmd());
  EXPECT_TRUE(client.get_state().ok());
  EXPECT_TRUE(client.pause().ok());
  const std::string text = slurp(log);
  EXPECT_NE(text.find("disk full"), std::string::npos) << text;
}

TEST(ServerRecord, SizeLimitEndsTheRecordingAndTheServerGoesOn) {
  const fs::path dir = temp_dir();
  const fs::path file = dir / "limited.sphrec", log = dir / "limited.log";
  auto server = server_logging_to(
      log, small_server({"--record", file.string(), "--record-limit", "0.05", "--rate", "100"}));
  ASSERT_TRUE(wait_until([&] { return slurp(log).find("size limit") != std::string::npos; }))
      << slurp(log);
  zmq::context_t ctx;
  net::CommandClient client(ctx, server->cmd());
  EXPECT_TRUE(client.get_state().ok());
  const rec::RecordingReader r(file);
  EXPECT_TRUE(r.complete());
  EXPECT_LE(fs::file_size(file), 50'000u);
  EXPECT_GE(count_topic(r, net::kTopicParticlesSpeed), 2u);
}

TEST(ServerRecord, KilledServerLeavesARecordingReadableToItsLastWholeFrame) {
  const fs::path file = temp_dir() / "killed.sphrec";
  {
    ServerProcess server(kServerBin, small_server({"--record", file.string(), "--rate", "100"}));
    std::this_thread::sleep_for(Millis(1500));
    server.signal(SIGKILL);
    server.wait(Millis(5000));
  }
  const rec::RecordingReader r(file);
  EXPECT_FALSE(r.complete());
  ASSERT_GE(count_topic(r, net::kTopicParticlesSpeed), 2u);
  for (std::size_t i = 0; i < r.records().size(); ++i) EXPECT_NO_THROW(r.read(i)) << i;
}

TEST(SphctlRecord, RecordsForSecondsStartingWithTheState) {
  const fs::path file = temp_dir() / "sphctl.sphrec";
  ServerProcess server(kServerBin, small_server());
  const auto result =
      run_program(kSphctlBin, {"--cmd", server.cmd(), "--pub", server.pub(), "--timeout", "5",
                               "record", file.string(), "--seconds", "1", "--mesh", "--zstd", "1"});
  ASSERT_EQ(result.exit_code, 0) << result.err;
  EXPECT_NE(result.out.find("recorded "), std::string::npos) << result.out;
  const rec::RecordingReader r(file);
  EXPECT_TRUE(r.complete());
  EXPECT_EQ(r.records()[0].topic, net::kTopicState);
  EXPECT_GE(count_topic(r, net::kTopicParticlesSpeed), 3u);
  EXPECT_GE(count_topic(r, net::kTopicMesh), 1u);
}

TEST(SphctlRecord, NoPublisherIsExitCodeThree) {
  const fs::path file = temp_dir() / "nobody.sphrec";
  const auto result =
      run_program(kSphctlBin, {"--cmd", "tcp://127.0.0.1:1", "--pub", "tcp://127.0.0.1:1",
                               "--timeout", "0.5", "record", file.string()});
  EXPECT_EQ(result.exit_code, 3) << result.err;
  EXPECT_NE(result.err.find("nothing published"), std::string::npos) << result.err;
}

// --- Replay --------------------------------------------------------------------------------------

class Replay : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    file_ = new fs::path(temp_dir() / "replay_source.sphrec");
    record_server(*file_, {"--record-mesh", "--rate", "60"}, 2.0);
  }
  static void TearDownTestSuite() { delete file_; }
  static fs::path* file_;

  // The recorded particle frames, in order.
  std::vector<v1::ParticleFrame> recorded_frames() {
    const rec::RecordingReader r(*file_);
    std::vector<v1::ParticleFrame> out;
    for (std::size_t i = 0; i < r.records().size(); ++i)
      if (r.records()[i].topic == net::kTopicParticlesSpeed) {
        out.emplace_back();
        out.back().ParseFromString(r.read(i));
      }
    return out;
  }
  zmq::context_t ctx;
};
fs::path* Replay::file_ = nullptr;

TEST_F(Replay, PausedReplayServesTheFirstFrameAndState) {
  ServerProcess replay(kReplayBin, {file_->string(), "--paused"});
  const auto frames = recorded_frames();
  net::CommandClient client(ctx, replay.cmd());
  const auto got = client.get_state();
  ASSERT_TRUE(got.ok()) << got.error;
  EXPECT_TRUE(got.state.paused());
  EXPECT_NE(got.state.scene_name().find("(replay)"), std::string::npos);
  // Only the recorded float32 topics are served: the State names no compact format, so a viewer
  // that prefers compact frames asks for float32 ones (viewer_session.cpp, take_state).
  EXPECT_EQ(got.state.compact_format_version(), 0u);
  EXPECT_EQ(got.state.frame(), frames[0].frame());
  net::Subscriber sub(ctx, replay.pub());
  sub.subscribe(net::kTopicParticles);  // plain: built from the recorded speed frames
  const auto msg = wait_for_frame(sub);
  ASSERT_TRUE(msg);
  EXPECT_EQ(msg->particles()->positions(), frames[0].positions());
  EXPECT_TRUE(msg->particles()->speed().empty());
  EXPECT_EQ(msg->particles()->revision(), got.state.revision());
}

TEST_F(Replay, StepAndSeekLandOnTheRecordedFrames) {
  ServerProcess replay(kReplayBin, {file_->string(), "--paused"});
  const auto frames = recorded_frames();
  ASSERT_GE(frames.size(), 10u);
  net::CommandClient client(ctx, replay.cmd());
  net::Subscriber sub(ctx, replay.pub());
  sub.subscribe(net::kTopicParticlesSpeed);
  auto r = client.step(3);
  ASSERT_TRUE(r.ok()) << r.error;
  EXPECT_EQ(r.state.frame(), frames[3].frame());
  const auto stepped = wait_for(sub, [&](const net::Published& m) {
    return m.particles() && m.particles()->frame() == frames[3].frame();
  });
  ASSERT_TRUE(stepped);
  EXPECT_EQ(stepped->particles()->positions(), frames[3].positions());
  EXPECT_EQ(stepped->particles()->speed(), frames[3].speed());

  // Seek to just after frame 7's time: the first frame at or after it is frame 8.
  const double t = (frames[7].sim_time() + frames[8].sim_time()) / 2;
  r = client.send(net::commands::seek(t));
  ASSERT_TRUE(r.ok()) << r.error;
  EXPECT_EQ(r.state.frame(), frames[8].frame());
  EXPECT_DOUBLE_EQ(r.state.sim_time(), frames[8].sim_time());
  // Backwards too, and the revision still grows.
  const std::uint64_t before = r.state.revision();
  r = client.send(net::commands::seek(frames[1].sim_time()));
  ASSERT_TRUE(r.ok()) << r.error;
  EXPECT_EQ(r.state.frame(), frames[1].frame());
  EXPECT_GT(r.state.revision(), before);
  r = client.send(net::commands::seek(frames.back().sim_time() + 10));
  EXPECT_EQ(r.code, v1::BAD_PARAMETER);
  EXPECT_NE(r.error.find("beyond the recording"), std::string::npos) << r.error;
}

TEST_F(Replay, LiveOnlyCommandsSayThisIsAReplay) {
  ServerProcess replay(kReplayBin, {file_->string(), "--paused"});
  net::CommandClient client(ctx, replay.cmd());
  for (const auto& r :
       {client.set({{"viscosity", 0.5}}), client.restart(), client.load_scene_json("{}")}) {
    EXPECT_EQ(r.status, net::CommandStatus::server_error);
    EXPECT_EQ(r.code, v1::NOT_LIVE);
    EXPECT_NE(r.error.find("this is a replay"), std::string::npos) << r.error;
  }
  EXPECT_EQ(client.resume().status, net::CommandStatus::ok);
  EXPECT_EQ(client.step(1).code, v1::BAD_STATE);  // playing: pause first, as on a server
}

TEST_F(Replay, PlaysAtTheRecordedPaceAndFasterWithSpeed) {
  ServerProcess replay(kReplayBin, {file_->string(), "--speed", "4"});
  net::Subscriber sub(ctx, replay.pub());
  sub.subscribe(net::kTopicState);
  sub.subscribe(net::kTopicParticlesSpeed);
  const auto frames = recorded_frames();
  // At four times the pace the 2 s recording ends within a second; it then pauses at its end.
  net::CommandClient client(ctx, replay.cmd());
  ASSERT_TRUE(wait_until([&] { return client.get_state().state.paused(); }, Millis(6000)));
  EXPECT_EQ(client.get_state().state.frame(), frames.back().frame());
  std::uint64_t seen = 0, revision = 0;
  while (auto m = sub.poll(Millis(0))) {
    if (m->state()) {
      EXPECT_GT(m->state()->revision(), revision);
      revision = m->state()->revision();
    }
    if (m->particles()) ++seen;
  }
  EXPECT_GE(seen, 3u);
}

TEST_F(Replay, SphctlWatchAndSpeedWorkAgainstIt) {
  ServerProcess replay(kReplayBin, {file_->string(), "--loop"});
  auto r = run_program(
      kSphctlBin, {"--pub", replay.pub(), "--timeout", "5", "watch", "--frames", "3", "--speed"});
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_GE(std::count(r.out.begin(), r.out.end(), '\n'), 3);
  r = run_program(kSphctlBin, {"--cmd", replay.cmd(), "--timeout", "5", "speed", "2"});
  EXPECT_EQ(r.exit_code, 0) << r.err;
  r = run_program(kSphctlBin, {"--cmd", replay.cmd(), "--timeout", "5", "speed", "1000"});
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("out of range"), std::string::npos) << r.err;
  r = run_program(kSphctlBin, {"--cmd", replay.cmd(), "--timeout", "5", "set", "viscosity=0.5"});
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("this is a replay"), std::string::npos) << r.err;
}

TEST_F(Replay, CutRecordingIsReplayedAndForeignFilesAreRefused) {
  const fs::path dir = temp_dir();
  const std::string bytes = slurp(*file_);
  const fs::path cut = dir / "cut.sphrec";
  {
    std::ofstream out(cut, std::ios::binary);
    out.write(bytes.data(), static_cast<std::streamsize>(bytes.size() * 2 / 3));
  }
  {
    ServerProcess replay(kReplayBin, {cut.string(), "--paused"});
    net::CommandClient client(ctx, replay.cmd());
    EXPECT_TRUE(client.get_state().ok());
  }
  const fs::path foreign = dir / "foreign.sphrec";
  {
    std::ofstream out(foreign);
    out << "{\"this\": \"is json\"}\n";
  }
  auto r = run_program(
      kReplayBin, {foreign.string(), "--pub", "tcp://127.0.0.1:*", "--cmd", "tcp://127.0.0.1:*"});
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("is not an sph recording"), std::string::npos) << r.err;
  const fs::path stub = dir / "stub.sphrec";
  {
    std::ofstream out(stub, std::ios::binary);
    out.write(bytes.data(), 40);  // the header and a few bytes of the first record
  }
  r = run_program(kReplayBin,
                  {stub.string(), "--pub", "tcp://127.0.0.1:*", "--cmd", "tcp://127.0.0.1:*"});
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("holds no whole record"), std::string::npos) << r.err;
}

TEST(LiveServer, RefusesReplayCommands) {
  ServerProcess server(kServerBin, small_server());
  zmq::context_t ctx;
  net::CommandClient client(ctx, server.cmd());
  const auto r = client.send(net::commands::seek(1));
  EXPECT_EQ(r.code, v1::NOT_LIVE);
  EXPECT_NE(r.error.find("live sph-server"), std::string::npos) << r.error;
}

}  // namespace
}  // namespace sph::test
