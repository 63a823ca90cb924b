// netbench: figures for the server's publishing path, for a list of particle counts:
//   - bytes per particle frame and its encoding time for every form (float32 positions, float32
//     with speed, compact positions, compact with speed), after `--flow` seconds of the dam break
//     (a flowing fluid, not the initial lattice), with the largest error of the compact positions;
//   - time to build + serialise a frame on the simulation thread, and to deliver it to a
//     subscriber over loopback TCP;
//   - the step rate with 0, 1 and 8 connected subscribers (in-process server, loopback TCP);
//   - the time from a `set` command to the first frame computed with the new value.
//   - with --link 20,100 (root only): frames per second a subscriber receives over a link limited
//     to each rate, in a network namespace netbench makes for it and removes afterwards.
//   - with --mesh ROUNDS: the float32 and compact mesh's bytes, the marching cubes' and the compact
//     encoding's time, then the step rate without and with one mesh subscriber (meshes are built
//     on the server's mesh worker, server/mesh_worker.h) in alternating windows.
// Usage: netbench --help
// Timings on a shared machine are noisy: run it more than once and compare.
#include <unistd.h>
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <mutex>
#include <numeric>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <cmath>
#include <zmq.hpp>
#include <zmq_addon.hpp>

#include "client.h"
#include "command_handler.h"
#include "compact_frame.h"
#include "frame_builder.h"
#include "mesh_worker.h"
#include "server.h"
#include "topics.h"
#include "wire_encode.h"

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
  double sim_time = 0;               // s of the dam break when measured
  std::size_t bytes_plain = 0, bytes_speed = 0;
  std::size_t bytes_compact = 0, bytes_compact_speed = 0;  // whole serialised messages
  std::size_t bytes_compact_positions = 0;                 // the positions array alone
  double compact_ms = 0;                                   // compact positions + serialise (median)
  double compact_speed_ms = 0;  // extra for speeds (computing |v| included) + serialise (median)
  double decode_ms = 0;         // a client's decode of the compact frame with speed (median)
  float step_m = 0, error_bound_m = 0, error_max_m = 0;  // grid step, stated bound, measured
  double build_ms = 0;    // build + serialise, positions only (median)
  double speed_ms = 0;    // extra for the speed array + second serialisation (median)
  double deliver_ms = 0;  // build + serialise + send + received by a SUB over TCP (median)
  double step_ms = 0;     // one simulation step, for comparison
};

// Measured directly on a SimState, without the server's threads.
FrameCost frame_cost(std::size_t n, int repeats, double flow_s) {
  FrameCost c;
  SimState state(scene_with(n), n * 2, sph::server::ServerParameters{});
  state.sim.step();  // moving particles and real statistics in the frame
  std::vector<double> steps;
  while (state.sim.time() < flow_s || steps.size() < 5) {
    const auto t = Clock::now();
    state.sim.step();
    steps.push_back(ms(Clock::now() - t));
  }
  // A step of the flowing fluid, for the share of it the encoding takes (median of the last 10).
  if (steps.size() > 10) steps.erase(steps.begin(), steps.end() - 10);
  c.step_ms = median(steps);
  c.sim_time = state.sim.time();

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

  // The compact forms, as the simulation thread builds them (server/sim_loop.cpp).
  std::vector<double> compact, compact_speed, decode;
  sph::v1::CompactParticleFrame cf;
  std::vector<float> speeds;
  sph::v1::ParticleFrame decoded;
  for (int i = 0; i < repeats; ++i) {
    sph::server::build_particle_frame(state, frame, false);
    const auto a = Clock::now();
    sph::server::build_compact_frame(state, frame, cf);
    zmq::message_t plain = sph::server::serialise(cf);
    const auto b = Clock::now();
    sph::server::compute_speeds(state, speeds);
    sph::server::add_compact_speed(speeds, cf);
    zmq::message_t with_speed = sph::server::serialise(cf);
    const auto d = Clock::now();
    compact.push_back(ms(b - a));
    compact_speed.push_back(ms(d - b));
    c.bytes_compact = plain.size();
    c.bytes_compact_speed = with_speed.size();
    c.bytes_compact_positions = cf.positions().size();
    sph::v1::CompactParticleFrame parsed;
    const auto e = Clock::now();
    parsed.ParseFromArray(with_speed.data(), static_cast<int>(with_speed.size()));
    if (auto err = sph::net::decode_compact_frame(parsed, decoded)) {
      std::cerr << "netbench: compact frame does not decode: " << *err << "\n";
      std::exit(1);
    }
    decode.push_back(ms(Clock::now() - e));
  }
  c.compact_ms = median(compact);
  c.compact_speed_ms = median(compact_speed);
  c.decode_ms = median(decode);
  c.step_m = cf.position_step();
  c.error_bound_m =
      sph::net::position_error_bound(sph::net::box_of(cf.box_size(), cf.orientation()), c.step_m);
  const float* truth = state.sim.particles().position_data();
  const auto* got = reinterpret_cast<const float*>(decoded.positions().data());
  for (std::size_t i = 0; i < 3 * state.sim.particles().size(); ++i)
    c.error_max_m = std::max(c.error_max_m, std::abs(got[i] - truth[i]));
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

// --- Meshes beside the steps ---------------------------------------------------------------------

// Receives meshes on its own thread and keeps their build times (MeshFrame.mesh_ms).
class MeshSubscriber {
 public:
  MeshSubscriber(zmq::context_t& ctx, const std::string& endpoint) : sub_(ctx, endpoint, 4) {
    sub_.subscribe(sph::net::kTopicMesh);
    thread_ = std::thread([this] {
      while (!stop_) {
        auto m = sub_.poll(std::chrono::milliseconds(50));
        if (!m || !m->mesh()) continue;
        std::lock_guard lock(mutex_);
        ms_.push_back(m->mesh()->mesh_ms());
      }
    });
  }
  ~MeshSubscriber() {
    stop_ = true;
    thread_.join();
  }
  std::vector<double> build_ms() {
    std::lock_guard lock(mutex_);
    return ms_;
  }

 private:
  sph::net::Subscriber sub_;
  std::atomic<bool> stop_{false};
  std::mutex mutex_;
  std::vector<double> ms_;
  std::thread thread_;
};

// Bytes of the float32 and the compact mesh of the flowing dam break, the compact encoding's time
// (on the mesh worker, not the simulation thread) and a client's decode.
void mesh_cost(std::size_t n, double flow_s, int repeats) {
  SimState state(scene_with(n), n * 2, sph::server::ServerParameters{});
  while (state.sim.time() < flow_s) state.sim.step();
  sph::server::MeshSnapshot snap;
  const float* xyz = state.sim.particles().position_data();
  snap.positions.assign(xyz, xyz + 3 * state.sim.particles().size());
  snap.settings = sph::server::mesh_settings(state);
  sph::SurfaceMesher mesher;
  sph::SurfaceMesh mesh;
  std::vector<double> build, encode, decode;
  std::size_t plain_bytes = 0, compact_bytes = 0;
  for (int i = 0; i < repeats; ++i) {
    build.push_back(sph::server::build_mesh(snap, mesher, mesh));
    sph::v1::MeshFrame plain;
    plain.set_protocol_version(sph::net::kProtocolVersion);
    sph::net::fill_mesh(mesh, plain);
    plain_bytes = plain.ByteSizeLong();
    const auto a = Clock::now();
    sph::v1::CompactMeshFrame c;
    for (int k = 0; k < 3; ++k) c.add_box_size(snap.settings.box_size[k]);
    sph::net::encode_compact_mesh(mesh.vertices, mesh.normals, mesh.indices,
                                  snap.settings.grid_spacing, c);
    const std::string bytes = c.SerializeAsString();
    encode.push_back(ms(Clock::now() - a));
    compact_bytes = bytes.size();
    const auto b = Clock::now();
    sph::v1::CompactMeshFrame parsed;
    parsed.ParseFromString(bytes);
    sph::v1::MeshFrame back;
    if (auto err = sph::net::decode_compact_mesh(parsed, back)) {
      std::cerr << "netbench: compact mesh does not decode: " << *err << "\n";
      std::exit(1);
    }
    decode.push_back(ms(Clock::now() - b));
  }
  std::printf(
      "\n== mesh of %zu particles at t = %.3f s (mesh_spacing %.2f h): %zu vertices, %zu "
      "triangles ==\n",
      state.sim.particles().size(), state.sim.time(), state.server.mesh_spacing,
      mesh.vertex_count(), mesh.triangle_count());
  std::printf("mesh bytes: float32 %zu, compact %zu (%.1fx smaller, %.2f bytes/vertex)\n",
              plain_bytes, compact_bytes,
              double(plain_bytes) / std::max<std::size_t>(1, compact_bytes),
              double(compact_bytes) / std::max<std::size_t>(1, mesh.vertex_count()));
  std::printf(
      "marching cubes %.2f ms, compact encode+serialise %.2f ms, client decode %.2f ms "
      "(medians of %d)\n",
      median(build), median(encode), median(decode), repeats);
  std::fflush(stdout);
}

// The step rate without and with one mesh subscriber, in alternating windows, and the mesh build
// time. Meshes are built on the server's mesh worker (server/mesh_worker.h) beside the steps.
int mesh_bench(std::size_t n, double window, int threads, int rounds, double mesh_rate) {
  ServerConfig config;
  config.pub_endpoint = "tcp://127.0.0.1:*";
  config.cmd_endpoint = "tcp://127.0.0.1:*";
  config.threads = threads;
  config.max_particles = n * 2;
  config.parameters.mesh_rate = mesh_rate;
  Server server(scene_with(n), config);
  server.start();
  zmq::context_t ctx;
  std::vector<double> without, with, mesh_ms;
  std::printf(
      "\n== meshes beside the steps: %zu particles, mesh_rate %.0f Hz, %d rounds of "
      "%.0f s windows ==\n",
      n, mesh_rate, rounds, window);
  // The dam break's steps grow dearer as it flows (more sub-steps), so odd rounds measure with
  // the mesh subscriber first: the drift then favours neither side.
  for (int round = 0; round < rounds; ++round) {
    double got = 0;
    const auto without_meshes = [&] {
      without.push_back(step_rate(server, ctx, 0, window).steps_per_second);
    };
    const auto with_meshes = [&] {
      MeshSubscriber meshes(ctx, server.pub_endpoint());
      with.push_back(step_rate(server, ctx, 0, window).steps_per_second);
      const auto ms = meshes.build_ms();
      got = static_cast<double>(ms.size());
      mesh_ms.insert(mesh_ms.end(), ms.begin(), ms.end());
    };
    if (round % 2 == 0) {
      without_meshes();
      with_meshes();
    } else {
      with_meshes();
      without_meshes();
    }
    std::printf(
        "round %d (%s first): %.3f steps/s without a mesh subscriber, %.3f with one "
        "(%.0f meshes received)\n",
        round, round % 2 ? "with" : "without", without.back(), with.back(), got);
    std::fflush(stdout);
  }
  const auto mmm = [](std::vector<double> v) {
    std::sort(v.begin(), v.end());
    char line[96];
    if (v.empty()) return std::string("none");
    std::snprintf(line, sizeof line, "%.3f / %.3f / %.3f", v.front(), v[v.size() / 2], v.back());
    return std::string(line);
  };
  std::printf("steps/s without meshes (min / median / max): %s\n", mmm(without).c_str());
  std::printf("steps/s with one mesh subscriber:           %s\n", mmm(with).c_str());
  std::vector<double> ratio;
  for (std::size_t i = 0; i < with.size() && i < without.size(); ++i)
    if (without[i] > 0) ratio.push_back(with[i] / without[i]);
  std::printf("with / without, per round:                  %s\n", mmm(ratio).c_str());
  std::printf("mesh build ms (min / median / max of %zu):   %s\n", mesh_ms.size(),
              mmm(mesh_ms).c_str());
  server.stop();
  return 0;
}

// --- Limited links ------------------------------------------------------------------------------

const char* form_topic(int form, std::string& storage) {
  switch (form) {
    case 0:
      storage = sph::net::kTopicParticles;
      break;
    case 1:
      storage = sph::net::kTopicParticlesSpeed;
      break;
    default:
      storage = sph::net::compact_topic(form == 3, 1);
  }
  return storage.c_str();
}

// Runs inside the namespace: a server on 127.0.0.1 runs the dam break for `flow_s`, then pauses
// (a paused server keeps publishing at its rate, so the link, not the step rate, limits what
// arrives); one subscriber per form in turn counts what it receives in `seconds`.
int link_child(double mbit, std::size_t n, double flow_s, double seconds, double rate_hz,
               int threads) {
  ServerConfig config;
  config.pub_endpoint = "tcp://127.0.0.1:*";
  config.cmd_endpoint = "tcp://127.0.0.1:*";
  config.threads = threads;
  config.max_particles = n * 2;
  config.publish_rate = rate_hz;
  Server server(scene_with(n), config);
  server.start();
  zmq::context_t ctx;
  sph::net::CommandClient client(ctx, server.cmd_endpoint(), std::chrono::seconds(120));
  while (true) {
    const auto st = client.get_state();
    if (!st.ok()) {
      std::cerr << "netbench: " << st.error << "\n";
      return 1;
    }
    if (st.state.sim_time() >= flow_s) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
  }
  client.pause();
  for (int form = 0; form < 4; ++form) {
    std::string topic;
    form_topic(form, topic);
    sph::net::Subscriber sub(ctx, server.pub_endpoint(), 4);
    sub.subscribe(topic);
    if (!sub.poll(std::chrono::seconds(20))) {
      std::printf("  %-16s no frame within 20 s\n", topic.c_str());
      continue;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(500));  // past the queue's first burst
    while (sub.poll(std::chrono::milliseconds(0))) {
    }
    std::uint64_t frames = 0, bytes = 0, missed = 0, last_seq = 0;
    const auto t0 = Clock::now();
    while (ms(Clock::now() - t0) < seconds * 1000) {
      auto m = sub.poll(std::chrono::milliseconds(100));
      if (!m || !m->particles()) continue;
      ++frames;
      bytes += m->bytes;
      const std::uint64_t seq = m->particles()->sequence();
      if (last_seq && seq > last_seq + 1) missed += seq - last_seq - 1;
      last_seq = seq;
    }
    const double t = ms(Clock::now() - t0) / 1000;
    std::printf(
        "  %3.0f Mbit/s  %-16s %6.1f frames/s received, %8.0f bytes/frame, %6.2f Mbit/s, "
        "%.1f frames/s missed (server publishes %.0f/s)\n",
        mbit, topic.c_str(), frames / t, frames ? double(bytes) / frames : 0.0, 8e-6 * bytes / t,
        missed / t, rate_hz);
    std::fflush(stdout);
  }
  server.stop();
  return 0;
}

int run_command(const std::string& command) {
  const int rc = std::system(command.c_str());
  if (rc != 0) std::cerr << "netbench: '" << command << "' failed (" << rc << ")\n";
  return rc;
}

// Makes a network namespace per rate, limits its own loopback with a token bucket, runs
// link_child in it and removes it again. The machine's own interfaces are never touched.
int link_bench(const std::vector<std::size_t>& rates, std::size_t n, double flow_s, double seconds,
               double rate_hz, int threads) {
  if (geteuid() != 0) {
    std::cerr << "netbench: --link needs root (it makes a network namespace and limits its "
                 "loopback with tc)\n";
    return 2;
  }
  char self[4096] = {};
  const ssize_t len = readlink("/proc/self/exe", self, sizeof self - 1);
  if (len <= 0) {
    std::cerr << "netbench: cannot find its own executable\n";
    return 1;
  }
  std::printf("\n== %zu particles over limited links (flowed %.2f s, then paused) ==\n", n, flow_s);
  std::fflush(stdout);
  int status = 0;
  for (std::size_t mbit : rates) {
    const std::string ns = "sphnetbench" + std::to_string(getpid());
    if (run_command("ip netns add " + ns) != 0) return 1;
    // Token bucket: `mbit` on average; the burst exceeds loopback's 64 KiB packets (tbf drops a
    // packet larger than its burst).
    const bool ok = run_command("ip netns exec " + ns + " ip link set lo up") == 0 &&
                    run_command("ip netns exec " + ns + " tc qdisc add dev lo root tbf rate " +
                                std::to_string(mbit) + "mbit burst 256kb latency 100ms") == 0;
    if (ok) {
      std::ostringstream cmd;
      cmd << "ip netns exec " << ns << " " << self << " --link-child " << mbit << " --particles "
          << n << " --flow " << flow_s << " --link-seconds " << seconds << " --rate " << rate_hz
          << " --threads " << threads;
      if (run_command(cmd.str()) != 0) status = 1;
    } else {
      status = 1;
    }
    run_command("ip netns del " + ns);
  }
  return status;
}

std::vector<std::size_t> parse_list(const std::string& text) {
  std::vector<std::size_t> out;
  std::stringstream in(text);
  for (std::string item; std::getline(in, item, ',');) out.push_back(std::stoul(item));
  return out;
}

}  // namespace

constexpr const char* kUsage =
    "usage: netbench [--particles 10000,100000,500000] [--flow SECONDS] [--forms-only]\n"
    "                [--window SECONDS] [--threads N]\n"
    "                [--link 20,100 [--link-seconds S] [--rate HZ]]\n"
    "  --particles   particle counts to measure\n"
    "  --flow        simulated seconds of the dam break before the frames are measured (0.2)\n"
    "  --forms-only  bytes and encode times of every form only (no step rates, no latency)\n"
    "  --window      seconds per step-rate figure (6)\n"
    "  --link        rates in Mbit/s: frames/s a subscriber receives of every form over a link\n"
    "                limited to each rate. NEEDS ROOT: makes a network namespace (ip netns add),\n"
    "                limits that namespace's own loopback (tc qdisc ... tbf), runs server and\n"
    "                subscriber on 127.0.0.1 inside it and removes it afterwards; the machine's\n"
    "                own interfaces are not touched. Uses the last --particles count.\n"
    "  --link-seconds  seconds per form and rate (8); --rate: the server's publish rate (30)\n"
    "  --mesh ROUNDS   step rate without and with one mesh subscriber in ROUNDS pairs of\n"
    "                windows (--window), and the mesh build time; uses the last --particles\n"
    "                count, --mesh-rate HZ (the server's mesh_rate, default its own)\n";

int main(int argc, char** argv) {
  std::vector<std::size_t> counts{10000, 100000};
  std::vector<std::size_t> link_rates;
  double window = 6, flow = 0.2, link_seconds = 8, rate_hz = 30, child_mbit = 0;
  int threads = 0, mesh_rounds = 0;
  double mesh_rate = sph::server::ServerParameters{}.mesh_rate;
  bool forms_only = false;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    const bool has_value = i + 1 < argc;
    if (arg == "--particles" && has_value) {
      counts = parse_list(argv[++i]);
    } else if (arg == "--window" && has_value) {
      window = std::atof(argv[++i]);
    } else if (arg == "--threads" && has_value) {
      threads = std::atoi(argv[++i]);
    } else if (arg == "--flow" && has_value) {
      flow = std::atof(argv[++i]);
    } else if (arg == "--forms-only") {
      forms_only = true;
    } else if (arg == "--link" && has_value) {
      link_rates = parse_list(argv[++i]);
    } else if (arg == "--link-seconds" && has_value) {
      link_seconds = std::atof(argv[++i]);
    } else if (arg == "--mesh" && has_value) {
      mesh_rounds = std::atoi(argv[++i]);
    } else if (arg == "--mesh-rate" && has_value) {
      mesh_rate = std::atof(argv[++i]);
    } else if (arg == "--rate" && has_value) {
      rate_hz = std::atof(argv[++i]);
    } else if (arg == "--link-child" && has_value) {  // internal: run inside the namespace
      child_mbit = std::atof(argv[++i]);
    } else if (arg == "--help" || arg == "-h") {
      std::cout << kUsage;
      return 0;
    } else {
      std::cerr << kUsage;
      return 2;
    }
  }
  if (counts.empty()) {
    std::cerr << kUsage;
    return 2;
  }
  if (child_mbit > 0)
    return link_child(child_mbit, counts.back(), flow, link_seconds, rate_hz, threads);
  if (mesh_rounds > 0) {
    mesh_cost(counts.back(), flow, 10);
    return mesh_bench(counts.back(), window, threads, mesh_rounds, mesh_rate);
  }
  if (!link_rates.empty())
    return link_bench(link_rates, counts.back(), flow, link_seconds, rate_hz, threads);
  std::printf("netbench: %u hardware threads; window %.1f s per step-rate figure\n",
              std::thread::hardware_concurrency(), window);
  if (std::FILE* f = std::fopen("/proc/loadavg", "r")) {
    char line[128] = {};
    if (std::fgets(line, sizeof line, f)) std::printf("load average: %s", line);
    std::fclose(f);
  }
  for (std::size_t n : counts) {
    const FrameCost c = frame_cost(n, 20, flow);
    std::printf("\n== %zu particles requested (%u made), dam break at t = %.3f s ==\n", n,
                c.particle_count, c.sim_time);
    std::printf("frame bytes: %zu (positions only), %zu (with speed)\n", c.bytes_plain,
                c.bytes_speed);
    std::printf(
        "build+serialise: %.3f ms; speed adds %.3f ms; build+send+receive over TCP: %.3f ms"
        " (medians of 20)\n",
        c.build_ms, c.speed_ms, c.deliver_ms);
    const double np = std::max<double>(1, c.particle_count);
    std::printf(
        "compact frame bytes: %zu (positions only: %.2f bytes/particle, the array alone %.2f), "
        "%zu (with speed: %.2f bytes/particle)\n",
        c.bytes_compact, c.bytes_compact / np, c.bytes_compact_positions / np,
        c.bytes_compact_speed, c.bytes_compact_speed / np);
    std::printf(
        "compact encode+serialise: %.3f ms; speed adds %.3f ms; client decode (with speed) "
        "%.3f ms (medians of 20)\n",
        c.compact_ms, c.compact_speed_ms, c.decode_ms);
    std::printf(
        "step %.1f ms (median of the last 10 while flowing): compact encoding %.2f%%, "
        "with speed %.2f%% of it\n",
        c.step_ms, 100 * c.compact_ms / c.step_ms,
        100 * (c.compact_ms + c.compact_speed_ms) / c.step_ms);
    std::printf("compact grid step %.3g mm; largest position error %.3g mm (bound %.3g mm)\n",
                1e3 * c.step_m, 1e3 * c.error_max_m, 1e3 * c.error_bound_m);
    std::fflush(stdout);
    if (forms_only) continue;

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
    if (step_ms > 0)
      std::printf("compact cost: %.3f ms (with speed %.3f ms) = %.3f%% (%.3f%%) of a step\n",
                  c.compact_ms, c.compact_ms + c.compact_speed_ms, 100 * c.compact_ms / step_ms,
                  100 * (c.compact_ms + c.compact_speed_ms) / step_ms);
    server.stop();
  }
  return 0;
}
