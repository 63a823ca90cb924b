// netbench: figures for the server's publishing path, for a list of particle counts:
//   - bytes per particle frame (positions only, and with speed);
//   - time to build + serialise a frame on the simulation thread, and to deliver it to a
//     subscriber over loopback TCP;
//   - the step rate with 0, 1 and 8 connected subscribers (in-process server, loopback TCP);
//   - the time from a `set` command to the first frame computed with the new value.
// Usage: netbench [--particles 10000,100000] [--window S] [--threads N]
// Timings on a shared machine are noisy: run it more than once and compare.
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <numeric>
#include <sstream>
#include <string>
#include <thread>
#include <vector>
#include <zmq.hpp>
#include <zmq_addon.hpp>

#include "client.h"
#include "command_handler.h"
#include "frame_builder.h"
#include "server.h"
#include "topics.h"

namespace {

using Clock = std::chrono::steady_clock;
using sph::server::Server;
using sph::server::ServerConfig;
using sph::server::SimState;

double ms(Clock::duration d) {
  return std::chrono::duration<double, std::milli>(d).count();
}

double median(std::vector<double> v) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

sph::SceneDesc scene_with(std::size_t n) {
  sph::SceneDesc s = sph::default_scene();
  s.params.particle_count = static_cast<double>(n);
  return s;
}

struct FrameCost {
  std::uint32_t particle_count = 0;  // what the fill made of the request
  std::size_t bytes_plain = 0, bytes_speed = 0;
  double build_ms = 0;    // build + serialise, positions only (median)
  double speed_ms = 0;    // extra for the speed array + second serialisation (median)
  double deliver_ms = 0;  // build + serialise + send + received by a SUB over TCP (median)
  double step_ms = 0;     // one simulation step, for comparison
};

// Measured directly on a SimState, without the server's threads.
FrameCost frame_cost(std::size_t n, int repeats) {
  FrameCost c;
  SimState state(scene_with(n), n * 2, sph::server::ServerParameters{});
  state.sim.step();  // moving particles and real statistics in the frame

  zmq::context_t ctx;
  zmq::socket_t pub(ctx, zmq::socket_type::pub);
  pub.set(zmq::sockopt::linger, 0);
  pub.bind("tcp://127.0.0.1:*");
  zmq::socket_t sub(ctx, zmq::socket_type::sub);
  sub.set(zmq::sockopt::subscribe, "");
  sub.connect(pub.get(zmq::sockopt::last_endpoint));
  std::this_thread::sleep_for(std::chrono::milliseconds(300));  // let the SUB connect

  std::vector<double> build, speed, deliver;
  sph::v1::ParticleFrame frame;
  for (int i = 0; i < repeats; ++i) {
    const auto a = Clock::now();
    sph::server::build_particle_frame(state, frame);
    zmq::message_t plain = sph::server::serialise(frame);
    const auto b = Clock::now();
    sph::server::add_speed(state, frame);
    zmq::message_t with_speed = sph::server::serialise(frame);
    const auto c2 = Clock::now();
    c.bytes_plain = plain.size();
    c.particle_count = frame.particle_count();
    c.bytes_speed = with_speed.size();
    build.push_back(ms(b - a));
    speed.push_back(ms(c2 - b));

    const auto d = Clock::now();
    sph::server::build_particle_frame(state, frame);
    std::array<zmq::message_t, 2> parts{
        zmq::message_t(sph::net::kTopicParticles.data(), sph::net::kTopicParticles.size()),
        sph::server::serialise(frame)};
    zmq::send_multipart(pub, parts);
    std::vector<zmq::message_t> got;
    (void)zmq::recv_multipart(sub, std::back_inserter(got));
    deliver.push_back(ms(Clock::now() - d));
  }
  c.build_ms = median(build);
  c.speed_ms = median(speed);
  c.deliver_ms = median(deliver);
  return c;
}

// Raw subscribers that receive and discard (what a viewer's network thread costs the server,
// without its parsing), drained by one thread.
class Subscribers {
 public:
  Subscribers(zmq::context_t& ctx, const std::string& endpoint, int count) {
    for (int i = 0; i < count; ++i) {
      sockets_.emplace_back(ctx, zmq::socket_type::sub);
      sockets_.back().set(zmq::sockopt::linger, 0);
      sockets_.back().set(zmq::sockopt::subscribe, sph::net::kTopicParticles);
      sockets_.back().connect(endpoint);
    }
    if (count > 0) thread_ = std::thread([this] { drain(); });
  }
  ~Subscribers() {
    stop_ = true;
    if (thread_.joinable()) thread_.join();
  }
  std::uint64_t messages() const { return messages_; }

 private:
  void drain() {
    std::vector<zmq::pollitem_t> items;
    for (auto& s : sockets_) items.push_back({s.handle(), 0, ZMQ_POLLIN, 0});
    while (!stop_) {
      zmq::poll(items.data(), items.size(), std::chrono::milliseconds(50));
      for (std::size_t i = 0; i < items.size(); ++i) {
        zmq::message_t m;
        while (sockets_[i].recv(m, zmq::recv_flags::dontwait))
          if (!m.more()) ++messages_;
      }
    }
  }
  std::vector<zmq::socket_t> sockets_;
  std::atomic<bool> stop_{false};
  std::atomic<std::uint64_t> messages_{0};
  std::thread thread_;
};

struct RateResult {
  double steps_per_second = 0;
  double frames_per_subscriber = 0;  // per second
};

RateResult step_rate(Server& server, zmq::context_t& ctx, int subscribers, double window_s) {
  Subscribers subs(ctx, server.pub_endpoint(), subscribers);
  sph::net::CommandClient client(ctx, server.cmd_endpoint(), std::chrono::seconds(60));
  std::this_thread::sleep_for(std::chrono::milliseconds(500));  // connect, settle
  const auto a = client.get_state();
  const std::uint64_t m0 = subs.messages();
  const auto t0 = Clock::now();
  std::this_thread::sleep_for(std::chrono::duration<double>(window_s));
  // Wait for the next snapshot so the window ends on a finished step.
  auto b = client.get_state();
  while (b.state.frame() == a.state.frame() && ms(Clock::now() - t0) < 120e3) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    b = client.get_state();
  }
  const double seconds = ms(Clock::now() - t0) / 1000;
  RateResult r;
  r.steps_per_second = (b.state.frame() - a.state.frame()) / seconds;
  if (subscribers > 0) r.frames_per_subscriber = (subs.messages() - m0) / seconds / subscribers;
  return r;
}

// From sending `set` to receiving the first frame computed with the new revision.
std::vector<double> set_latency(Server& server, zmq::context_t& ctx, int repeats,
                                sph::v1::StepStats& last_stats) {
  sph::net::Subscriber sub(ctx, server.pub_endpoint(), 4);
  sub.subscribe(sph::net::kTopicParticles);
  sph::net::CommandClient client(ctx, server.cmd_endpoint(), std::chrono::seconds(60));
  std::vector<double> out;
  for (int i = 0; i < repeats; ++i) {
    sub.drain_latest();
    const auto t0 = Clock::now();
    const auto r = client.set({{"gravity", i % 2 ? 9.81 : 9.80}});
    if (!r.ok()) {
      std::cerr << "netbench: set failed: " << r.error << "\n";
      break;
    }
    while (true) {
      auto m = sub.poll(std::chrono::seconds(60));
      if (!m) break;
      if (m->particles() && m->particles()->revision() >= r.state.revision()) {
        last_stats = m->particles()->stats();
        out.push_back(ms(Clock::now() - t0));
        break;
      }
    }
  }
  return out;
}

std::vector<std::size_t> parse_list(const std::string& text) {
  std::vector<std::size_t> out;
  std::stringstream in(text);
  for (std::string item; std::getline(in, item, ',');) out.push_back(std::stoul(item));
  return out;
}

}  // namespace

int main(int argc, char** argv) {
  std::vector<std::size_t> counts{10000, 100000};
  double window = 6;
  int threads = 0;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    const bool has_value = i + 1 < argc;
    if (arg == "--particles" && has_value) {
      counts = parse_list(argv[++i]);
    } else if (arg == "--window" && has_value) {
      window = std::atof(argv[++i]);
    } else if (arg == "--threads" && has_value) {
      threads = std::atoi(argv[++i]);
    } else {
      std::cerr << "usage: netbench [--particles 10000,100000] [--window SECONDS] [--threads N]\n";
      return 2;
    }
  }
  std::printf("netbench: %u hardware threads; window %.1f s per step-rate figure\n",
              std::thread::hardware_concurrency(), window);
  for (std::size_t n : counts) {
    const FrameCost c = frame_cost(n, 20);
    std::printf("\n== %zu particles requested ==\n", n);
    std::printf("frame bytes: %zu (positions only), %zu (with speed)\n", c.bytes_plain,
                c.bytes_speed);
    std::printf(
        "build+serialise: %.3f ms; speed adds %.3f ms; build+send+receive over TCP: %.3f ms"
        " (medians of 20)\n",
        c.build_ms, c.speed_ms, c.deliver_ms);

    ServerConfig config;
    config.pub_endpoint = "tcp://127.0.0.1:*";
    config.cmd_endpoint = "tcp://127.0.0.1:*";
    config.threads = threads;
    config.max_particles = n * 2;
    Server server(scene_with(n), config);
    server.start();
    zmq::context_t ctx;
    double idle_rate = 0;
    for (int subs : {0, 1, 8}) {
      const RateResult r = step_rate(server, ctx, subs, window);
      if (subs == 0) idle_rate = r.steps_per_second;
      std::printf("step rate with %d subscribers: %.2f steps/s", subs, r.steps_per_second);
      if (subs > 0) std::printf(" (%.1f frames/s each)", r.frames_per_subscriber);
      std::printf("\n");
    }
    sph::v1::StepStats stats;
    const auto lat = set_latency(server, ctx, n >= 50000 ? 3 : 8, stats);
    if (!lat.empty())
      std::printf("set -> first frame with the new revision: median %.1f ms, max %.1f ms (%zu)\n",
                  median(lat), *std::max_element(lat.begin(), lat.end()), lat.size());
    // The simulation thread's share: building + serialising one frame against one step.
    const double step_ms = idle_rate > 0 ? 1000 / idle_rate : 0;
    std::printf(
        "in the server: particles %u, step %.1f ms (server's update_ms), frame build %.3f "
        "ms (publish_ms)\n",
        c.particle_count, stats.update_ms(), stats.publish_ms());
    if (step_ms > 0)
      std::printf(
          "publishing cost: %.3f ms per frame = %.3f%% of a %.1f ms step (1 / steps/s, "
          "0 subscribers); at most one frame per step is built\n",
          c.build_ms, 100 * c.build_ms / step_ms, step_ms);
    server.stop();
  }
  return 0;
}
