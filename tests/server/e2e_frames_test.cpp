// Publishing over real sockets: rates, many subscribers, a stuck subscriber, signals.
#include <gtest/gtest.h>
#include <signal.h>

#include <cmath>
#include <iostream>
#include <thread>

#include "codec.h"

#include "e2e_util.h"

namespace sph::test {
namespace {

using Clock = std::chrono::steady_clock;

TEST(ServerFrames, ThreeSubscribersGetFramesAtTheSetRateWithTheRightCount) {
  ServerProcess server(kServerBin, small_server({"--rate", "20"}));
  zmq::context_t ctx;
  net::CommandClient client(ctx, server.cmd());
  const auto state = client.get_state();
  ASSERT_TRUE(state.ok()) << state.error;
  const std::uint32_t count = state.state.particle_count();
  ASSERT_GT(count, 0u);

  std::vector<std::unique_ptr<net::Subscriber>> subs;
  for (int i = 0; i < 3; ++i) {
    subs.push_back(std::make_unique<net::Subscriber>(ctx, server.pub()));
    subs.back()->subscribe(net::kTopicParticles);
    ASSERT_TRUE(wait_for_frame(*subs.back())) << "subscriber " << i << " got no frame";
  }
  for (auto& s : subs) s->drain_latest();  // start counting from now
  std::vector<int> frames(3, 0);
  const auto start = Clock::now();
  const auto window = std::chrono::seconds(2);
  while (Clock::now() - start < window) {
    for (int i = 0; i < 3; ++i) {
      while (auto msg = subs[i]->poll()) {
        ASSERT_NE(msg->particles(), nullptr);
        EXPECT_EQ(msg->particles()->particle_count(), count);
        EXPECT_EQ(msg->particles()->positions().size(), count * 12u);
        ++frames[i];
      }
    }
    std::this_thread::sleep_for(Millis(2));
  }
  // 20 Hz for 2 s is 40 frames; the machine is shared, so allow slack below, little above.
  for (int i = 0; i < 3; ++i) {
    EXPECT_GE(frames[i], 24) << "subscriber " << i;
    EXPECT_LE(frames[i], 44) << "subscriber " << i;
    EXPECT_EQ(subs[i]->dropped(), 0u) << subs[i]->last_drop_reason();
  }
}

// Frames the simulation advances per second, read from published frame numbers.
double step_rate(net::Subscriber& sub, std::chrono::milliseconds window) {
  auto first = wait_for_frame(sub);
  if (!first) return 0;
  const auto t0 = Clock::now();
  std::uint64_t last = first->particles()->frame();
  while (Clock::now() - t0 < window)
    if (auto m = sub.poll(Millis(20)); m && m->particles()) last = m->particles()->frame();
  return (last - first->particles()->frame()) /
         std::chrono::duration<double>(Clock::now() - t0).count();
}

TEST(ServerFrames, StoppedSubscriberDoesNotSlowTheOthers) {
  // Frames of 3000 particles (36 kB) at 100 Hz fill a stuck subscriber's socket buffers quickly.
  ServerProcess server(kServerBin, {"--threads", "1", "--set", "particle_count=3000", "--rate",
                                    "100", "--subscriber-queue", "4"});
  zmq::context_t ctx;
  net::Subscriber reader(ctx, server.pub());
  reader.subscribe(net::kTopicParticles);
  const double before = step_rate(reader, Millis(1500));
  ASSERT_GT(before, 0);
  const long rss_before = server.resident_kb();

  net::Subscriber stuck(ctx, server.pub(), 1);
  stuck.subscribe(net::kTopicParticles);
  stuck.subscribe(net::kTopicParticlesSpeed);
  ASSERT_TRUE(wait_for_frame(stuck));  // connected; from here on it never reads again
  const double during = step_rate(reader, Millis(2500));
  const long rss_after = server.resident_kb();
  std::cout << "steps/s before a stuck subscriber " << before << ", with it " << during
            << "; server memory " << rss_before << " -> " << rss_after << " kB\n";

  // The stuck subscriber must not stall the simulation: same step rate within the noise of a
  // loaded machine (a blocking publisher would drop it to ~0).
  EXPECT_GT(during, 0.5 * before) << "before " << before << " steps/s, during " << during;
  // Its queue is bounded: the server's memory does not grow with the frames it cannot deliver
  // (2.5 s at 100 Hz of 36 kB frames would be 9 MB per topic).
#ifndef __SANITIZE_ADDRESS__  // AddressSanitizer's quarantine holds freed memory: RSS means little
  EXPECT_LT(rss_after - rss_before, 8 * 1024) << "kB";
#endif
}

TEST(ServerFrames, SpeedIsSentOnlyOnItsTopic) {
  ServerProcess server(kServerBin, small_server());
  zmq::context_t ctx;
  net::Subscriber plain(ctx, server.pub());
  plain.subscribe(net::kTopicParticles);
  auto p = wait_for_frame(plain);
  ASSERT_TRUE(p);
  EXPECT_TRUE(p->particles()->speed().empty());

  net::Subscriber speed(ctx, server.pub());
  speed.subscribe(net::kTopicParticlesSpeed);
  auto s = wait_for_frame(speed);
  ASSERT_TRUE(s);
  EXPECT_EQ(s->topic, net::kTopicParticlesSpeed);
  const std::uint32_t n = s->particles()->particle_count();
  ASSERT_EQ(s->particles()->speed().size(), n * 4u);
  std::vector<float> v;
  ASSERT_TRUE(net::unpack_floats(s->particles()->speed(), v, n));
  for (float x : v) {
    EXPECT_TRUE(std::isfinite(x));
    EXPECT_GE(x, 0.f);
  }
  // Plain frames stay plain while someone else wants speed.
  plain.drain_latest();
  p = wait_for_frame(plain);
  ASSERT_TRUE(p);
  EXPECT_TRUE(p->particles()->speed().empty());
}

TEST(ServerFrames, RealtimePacesSimulatedTimeToTheWallClock) {
  // 100 particles with the largest step run far faster than real time unpaced.
  ServerProcess server(kServerBin, {"--threads", "1", "--set", "particle_count=100", "--set",
                                    "time_step=0.02", "--realtime"});
  zmq::context_t ctx;
  net::Subscriber sub(ctx, server.pub());
  sub.subscribe(net::kTopicParticles);
  auto a = wait_for_frame(sub);
  ASSERT_TRUE(a);
  const auto t0 = Clock::now();
  std::this_thread::sleep_for(Millis(1500));
  sub.drain_latest();
  auto b = wait_for_frame(sub);
  ASSERT_TRUE(b);
  const double wall = std::chrono::duration<double>(Clock::now() - t0).count();
  const double sim = b->particles()->sim_time() - a->particles()->sim_time();
  // Never ahead of the wall clock (one step and one frame period of slack).
  EXPECT_LE(sim, wall + 0.02 + 0.05) << "sim " << sim << " s in " << wall << " s";
  EXPECT_GT(sim, 0.0);
}

TEST(ServerFrames, SigtermStopsPromptlyWithExitCode0) {
  ServerProcess server(kServerBin, small_server());
  zmq::context_t ctx;
  net::Subscriber sub(ctx, server.pub());
  sub.subscribe(net::kTopicParticles);
  ASSERT_TRUE(wait_for_frame(sub));
  const auto t0 = Clock::now();
  server.signal(SIGTERM);
  const auto code = server.wait(Millis(1000));
  ASSERT_TRUE(code) << "still running 1 s after SIGTERM";
  EXPECT_EQ(*code, 0);
  EXPECT_LT(Clock::now() - t0, Millis(1000));
}

TEST(ServerFrames, SigintStopsPromptlyWithExitCode0) {
  ServerProcess server(kServerBin, small_server());
  server.signal(SIGINT);
  const auto code = server.wait(Millis(1000));
  ASSERT_TRUE(code) << "still running 1 s after SIGINT";
  EXPECT_EQ(*code, 0);
}

TEST(ServerFrames, NonLoopbackEndpointNeedsAllowRemote) {
  const auto r =
      run_program(kServerBin, {"--pub", "tcp://0.0.0.0:*", "--cmd", "tcp://127.0.0.1:*"});
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("--allow-remote"), std::string::npos) << r.err;
}

TEST(ServerFrames, IpcEndpointsWork) {
  const std::string dir = ::testing::TempDir();
  const std::string pub = "ipc://" + dir + "sph-e2e-pub-" + std::to_string(getpid());
  const std::string cmd = "ipc://" + dir + "sph-e2e-cmd-" + std::to_string(getpid());
  ServerProcess server(kServerBin, small_server({"--pub", pub, "--cmd", cmd}));
  EXPECT_EQ(server.pub(), pub);
  zmq::context_t ctx;
  net::Subscriber sub(ctx, server.pub());
  sub.subscribe(net::kTopicParticles);
  EXPECT_TRUE(wait_for_frame(sub));
  net::CommandClient client(ctx, server.cmd());
  EXPECT_TRUE(client.get_state().ok());
}

}  // namespace
}  // namespace sph::test
