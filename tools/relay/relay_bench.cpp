// sph-relay-bench: what a relay delivers. N subscribers on the relay count the particle frames
// they get over a time window; one more subscriber on the relay and one straight on the server,
// polled together in one thread, give the latency the relay adds (arrival through the relay minus
// arrival direct, per frame counter). Prints frames/s per subscriber (min / median / max) and the
// added latency (min / median / max, ms).
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <map>
#include <string>
#include <thread>
#include <vector>
#include <zmq.hpp>

#include "recording.h"
#include "topics.h"

namespace {
using Clock = std::chrono::steady_clock;

zmq::socket_t subscriber(zmq::context_t& ctx, const std::string& ep) {
  zmq::socket_t s(ctx, zmq::socket_type::sub);
  s.set(zmq::sockopt::rcvhwm, 16);
  s.set(zmq::sockopt::linger, 0);
  s.connect(ep);
  s.set(zmq::sockopt::subscribe, sph::net::kTopicParticles);
  return s;
}

// The frame counter of a message read from `s`, or nothing.
std::optional<std::uint64_t> read_frame(zmq::socket_t& s) {
  zmq::message_t topic, body;
  if (!s.recv(topic, zmq::recv_flags::dontwait)) return std::nullopt;
  if (!topic.more() || !s.recv(body, zmq::recv_flags::dontwait)) return std::nullopt;
  std::uint64_t frame = 0;
  double t = 0;
  sph::rec::scan_frame_and_time(topic.to_string_view(), body.to_string_view(), frame, t);
  return frame;
}
}  // namespace

int main(int argc, char** argv) {
  if (argc < 5) {
    std::fprintf(stderr, "usage: sph-relay-bench SERVER_PUB RELAY_PUB SUBSCRIBERS SECONDS\n");
    return 2;
  }
  const std::string server = argv[1], relay = argv[2];
  const int n = std::stoi(argv[3]);
  const double seconds = std::stod(argv[4]);
  zmq::context_t ctx(2);
  std::vector<zmq::socket_t> subs;
  for (int i = 0; i < n - 1; ++i) subs.push_back(subscriber(ctx, relay));
  zmq::socket_t direct = subscriber(ctx, server), via = subscriber(ctx, relay);
  std::this_thread::sleep_for(std::chrono::milliseconds(1000));  // let subscriptions settle

  std::vector<long> counts(n, 0);
  std::atomic<bool> stop{false};
  std::thread counter([&] {
    std::vector<zmq::pollitem_t> items;
    for (auto& s : subs) items.push_back({s.handle(), 0, ZMQ_POLLIN, 0});
    while (!stop) {
      zmq::poll(items.data(), items.size(), std::chrono::milliseconds(50));
      for (std::size_t i = 0; i < subs.size(); ++i)
        while (read_frame(subs[i])) ++counts[i];
    }
  });
  std::map<std::uint64_t, Clock::time_point> direct_at, via_at;
  const auto end = Clock::now() + std::chrono::duration_cast<Clock::duration>(
                                      std::chrono::duration<double>(seconds));
  zmq::pollitem_t items[2] = {{direct.handle(), 0, ZMQ_POLLIN, 0}, {via.handle(), 0, ZMQ_POLLIN, 0}};
  while (Clock::now() < end) {
    zmq::poll(items, 2, std::chrono::milliseconds(50));
    const auto now = Clock::now();
    while (auto f = read_frame(direct)) direct_at.emplace(*f, now);
    while (auto f = read_frame(via)) {
      via_at.emplace(*f, now);
      ++counts[n - 1];
    }
  }
  stop = true;
  counter.join();
  std::vector<double> rate, lag;
  for (long c : counts) rate.push_back(c / seconds);
  for (const auto& [frame, t] : via_at)
    if (auto it = direct_at.find(frame); it != direct_at.end())
      lag.push_back(std::chrono::duration<double, std::milli>(t - it->second).count());
  std::sort(rate.begin(), rate.end());
  std::sort(lag.begin(), lag.end());
  std::printf("%d subscribers, %.0f s: frames/s per subscriber min %.1f median %.1f max %.1f "
              "(direct %.1f)\n",
              n, seconds, rate.front(), rate[rate.size() / 2], rate.back(),
              direct_at.size() / seconds);
  if (!lag.empty())
    std::printf("added latency over %zu frames: min %.2f median %.2f max %.2f ms\n", lag.size(),
                lag.front(), lag[lag.size() / 2], lag.back());
  return 0;
}
