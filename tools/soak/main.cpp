// sph-soak: a bounded soak test of sph-server on loopback. Starts the server, measures its step
// rate with one well-behaved viewer, then lets N misbehaving clients loose (connect, subscribe,
// valid and invalid commands, stop reading, abandon requests, disconnect, come back) while the
// viewer keeps measuring and the server's resident memory is sampled. Prints the figures and
// exits 0 only when the server kept up (rate within the tolerance), its memory stayed bounded,
// every valid command was applied, every invalid one refused, and it never stopped.
#include <CLI/CLI.hpp>
#include <algorithm>
#include <cstdlib>
#include <iomanip>
#include <iostream>
#include <memory>
#include <numeric>
#include <thread>

#include "chaos_client.h"
#include "curve_keys.h"
#include "child_process.h"
#include "step_rate_meter.h"

namespace {

using namespace std::chrono_literals;
using Clock = std::chrono::steady_clock;

struct Options {
  std::string server = SPH_SERVER_BIN;
  // A column at rest: every step costs the same, so the rate measures the server, not the flow
  // (a dam break sub-steps more while it splashes, which would swamp the comparison).
  std::string scene = std::string(SPH_SCENES_DIR) + "/still_water.json";
  double seconds = 120;          // chaos phase
  double baseline_seconds = 15;  // one viewer only, before and again after the clients
  double warmup_seconds = 3;
  int clients = 32;
  int particles = 3000;
  int threads = 1;
  double rate_tolerance = 0.2;
  bool check_rate = true;
  double rss_growth_mb = 32;
  bool curve = false;
  std::uint32_t seed = 1;
};

struct Samples {
  std::vector<double> rates;                        // steps/s per one-second window
  std::vector<std::pair<double, long>> rss;         // (seconds into the phase, kB)
  double wall_seconds = 0, server_cpu_seconds = 0;  // over the phase
  double mean_rate() const {
    return rates.empty() ? 0 : std::accumulate(rates.begin(), rates.end(), 0.0) / rates.size();
  }
  long peak_rss(double from, double to) const {
    long peak = 0;
    for (auto [t, kb] : rss)
      if (t >= from && t < to) peak = std::max(peak, kb);
    return peak;
  }
};

// One-second windows of the meter, with an RSS sample after each; false if the server died.
bool observe(sph::soak::StepRateMeter& meter, sph::proc::ServerProcess& server, double seconds,
             Samples& out) {
  const auto start = Clock::now();
  const double cpu_start = server.cpu_seconds();
  while (std::chrono::duration<double>(Clock::now() - start).count() < seconds) {
    if (auto rate = meter.measure(1000ms)) out.rates.push_back(*rate);
    if (!server.alive()) return false;
    out.rss.emplace_back(std::chrono::duration<double>(Clock::now() - start).count(),
                         server.resident_kb());
    out.wall_seconds = std::chrono::duration<double>(Clock::now() - start).count();
    out.server_cpu_seconds = server.cpu_seconds() - cpu_start;
  }
  return true;
}

// A temporary folder for the server's log and the keys; removed at exit.
struct WorkDir {
  std::filesystem::path path;
  WorkDir() {
    std::string pattern = (std::filesystem::temp_directory_path() / "sph-soak-XXXXXX").string();
    if (!::mkdtemp(pattern.data())) throw std::runtime_error("mkdtemp failed");
    path = pattern;
  }
  ~WorkDir() {
    std::error_code ec;
    std::filesystem::remove_all(path, ec);
  }
};

struct Keys {
  std::vector<std::string> server_args;
  sph::net::ClientSecurity steer, watch;
};

// Server key, one steering and one watch-only client key, as files in `dir`.
Keys make_keys(const std::filesystem::path& dir) {
  using namespace sph::net;
  const KeyPair server = generate_key_pair(), steer = generate_key_pair(),
                watch = generate_key_pair();
  write_key_pair(server, dir, "server");
  write_key_pair(steer, dir / "steer", "steer");
  write_key_pair(watch, dir / "watch", "watch");
  std::filesystem::remove(dir / "steer/steer.key_secret");
  std::filesystem::remove(dir / "watch/watch.key_secret");
  return {{"--curve-secret", (dir / "server.key_secret").string(), "--allow-steer",
           (dir / "steer").string(), "--allow-watch", (dir / "watch").string()},
          ClientSecurity(steer, server.public_key),
          ClientSecurity(watch, server.public_key)};
}

void print_rates(const char* label, const Samples& s) {
  const auto [lo, hi] = std::minmax_element(s.rates.begin(), s.rates.end());
  std::cout << std::left << std::setw(28) << label << std::right << std::fixed
            << std::setprecision(1) << s.mean_rate() << " steps/s (windows: " << s.rates.size();
  if (!s.rates.empty()) std::cout << ", min " << *lo << ", max " << *hi;
  std::cout << ")\n";
  // How much CPU the server got: on a shared machine a lower rate with a lower share is the
  // machine's contention, not the server's; steps per CPU-second shows what the server did with it.
  if (s.wall_seconds > 0 && s.server_cpu_seconds > 0)
    std::cout << std::setw(28) << ""
              << "server CPU " << std::setprecision(0)
              << 100 * s.server_cpu_seconds / s.wall_seconds << "% of one core, "
              << std::setprecision(1) << s.mean_rate() * s.wall_seconds / s.server_cpu_seconds
              << " steps per server CPU-second\n";
}

}  // namespace

int main(int argc, char** argv) {
  Options o;
  CLI::App app{"sph-soak: bounded soak test of sph-server on loopback (see docs/remote.md)"};
  app.add_option("--server", o.server, "sph-server binary")->capture_default_str();
  app.add_option("--scene", o.scene, "scene file for the server")->capture_default_str();
  app.add_option("--seconds", o.seconds, "length of the misbehaving-clients phase")
      ->check(CLI::Range(1.0, 86400.0))
      ->capture_default_str();
  app.add_option("--baseline-seconds", o.baseline_seconds, "one-viewer rate measurement")
      ->check(CLI::Range(2.0, 3600.0))
      ->capture_default_str();
  app.add_option("--clients", o.clients, "misbehaving clients")
      ->check(CLI::Range(1, 1000))
      ->capture_default_str();
  app.add_option("--particles", o.particles, "particle count of the server's scene")
      ->check(CLI::Range(100, 1'000'000))
      ->capture_default_str();
  app.add_option("--threads", o.threads, "server simulation threads")->capture_default_str();
  app.add_option("--rate-tolerance", o.rate_tolerance,
                 "largest allowed drop of the step rate, as a fraction of the baseline")
      ->capture_default_str();
  app.add_flag("!--no-rate-check", o.check_rate,
               "report the step rates but do not fail on them (for loaded machines and ctest)");
  app.add_option("--rss-growth-mb", o.rss_growth_mb,
                 "largest allowed growth of the peak RSS from the first to the second half")
      ->capture_default_str();
  app.add_flag("--curve", o.curve, "CURVE keys on: a quarter of the clients hold a watch-only key");
  app.add_option("--seed", o.seed, "random seed of the clients")->capture_default_str();
  CLI11_PARSE(app, argc, argv);

  try {
    WorkDir work;
    Keys keys;
    std::vector<std::string> args{"--scene",   o.scene,
                                  "--threads", std::to_string(o.threads),
                                  "--set",     "particle_count=" + std::to_string(o.particles)};
    if (o.curve) {
      keys = make_keys(work.path / "keys");
      args.insert(args.end(), keys.server_args.begin(), keys.server_args.end());
    }
    sph::proc::ServerProcess server(o.server, args, {.log_file = work.path / "server.log"},
                                    std::chrono::seconds(20));
    std::cout << "server pid " << server.pid() << " pub " << server.pub() << " cmd " << server.cmd()
              << (o.curve ? " (CURVE)" : "") << "\n";

    zmq::context_t context(2);
    sph::soak::StepRateMeter meter(context, server.pub(), keys.steer);
    Samples warmup, before, chaos, after;
    bool alive = observe(meter, server, o.warmup_seconds, warmup) &&
                 observe(meter, server, o.baseline_seconds, before);

    std::atomic<bool> stop{false};
    std::vector<std::unique_ptr<sph::soak::ChaosClient>> clients;
    std::vector<std::thread> threads;
    for (int i = 0; alive && i < o.clients; ++i) {
      sph::soak::ClientSettings settings;
      settings.pub = server.pub();
      settings.cmd = server.cmd();
      settings.may_steer = !(o.curve && i % 4 == 3);
      settings.security = settings.may_steer ? keys.steer : keys.watch;
      settings.seed = o.seed * 7919 + static_cast<std::uint32_t>(i);
      clients.push_back(std::make_unique<sph::soak::ChaosClient>(context, settings));
    }
    for (auto& client : clients) threads.emplace_back([&, c = client.get()] { c->run(stop); });
    if (alive) alive = observe(meter, server, o.seconds, chaos);
    stop = true;
    for (auto& t : threads) t.join();
    // One viewer again: the mean of before and after cancels a slow drift of the machine's load.
    if (alive) alive = observe(meter, server, o.baseline_seconds, after);
    Samples baseline = before;
    baseline.rates.insert(baseline.rates.end(), after.rates.begin(), after.rates.end());
    baseline.wall_seconds += after.wall_seconds;
    baseline.server_cpu_seconds += after.server_cpu_seconds;

    sph::soak::Tally total;
    for (const auto& client : clients) total.merge(client->tally());
    // The server must still answer, then stop cleanly.
    sph::net::CommandClient probe(context, server.cmd(), 5000ms, keys.steer);
    const bool answers = alive && probe.get_state().ok();
    const auto exit_code = server.terminate(3000ms);

    const double ratio = baseline.mean_rate() > 0 ? chaos.mean_rate() / baseline.mean_rate() : 0;
    const long first_half = chaos.peak_rss(0, o.seconds / 2);
    const long second_half = chaos.peak_rss(o.seconds / 2, 1e9);
    const double growth_mb = (second_half - first_half) / 1024.0;

    std::cout << "\n--- sph-soak: " << o.clients << " clients for " << o.seconds << " s, "
              << o.particles << " particles, " << o.threads << " server thread(s) ---\n";
    print_rates("one viewer, before:", before);
    print_rates("one viewer, after:", after);
    print_rates("one viewer, both:", baseline);
    print_rates("step rate, with clients:", chaos);
    std::cout << std::setprecision(3) << "rate ratio: " << ratio
              << (o.check_rate ? "" : " (not checked)") << "\n"
              << "server RSS: baseline peak " << before.peak_rss(0, 1e9) / 1024
              << " MB, first half peak " << first_half / 1024 << " MB, second half peak "
              << second_half / 1024 << " MB (growth " << std::setprecision(1) << growth_mb
              << " MB)\n"
              << "client sessions " << total.sessions << ", frames received " << total.frames
              << ", stalls " << total.stalls << ", abandoned requests " << total.abandoned << "\n"
              << "valid commands " << total.valid_sent << ", applied " << total.valid_applied
              << "; invalid commands " << total.invalid_sent << ", refused "
              << total.invalid_refused << "; wrong outcomes " << total.wrong_outcomes
              << ", unanswered " << total.unanswered << "\n"
              << "server alive throughout: " << (alive ? "yes" : "NO")
              << ", answers afterwards: " << (answers ? "yes" : "NO") << ", exit code on SIGTERM: "
              << (exit_code ? std::to_string(*exit_code) : "none (did not stop)") << "\n";
    for (const auto& p : total.problems) std::cout << "  problem: " << p << "\n";

    std::vector<std::string> failures;
    if (!alive || !answers) failures.push_back("the server stopped or stopped answering");
    if (exit_code != 0) failures.push_back("the server did not exit cleanly on SIGTERM");
    if (total.wrong_outcomes || total.unanswered)
      failures.push_back("a command was not handled as expected");
    if (total.valid_sent == 0 || total.invalid_sent == 0)
      failures.push_back("no commands were sent");
    if (growth_mb > o.rss_growth_mb) failures.push_back("server memory kept growing");
    if (o.check_rate && ratio < 1 - o.rate_tolerance)
      failures.push_back("the step rate dropped beyond the tolerance");
    if (!alive) std::cout << "server log:\n" << server.process().output() << "\n";
    for (const auto& f : failures) std::cout << "FAIL: " << f << "\n";
    std::cout << (failures.empty() ? "PASS\n" : "");
    return failures.empty() ? 0 : 1;
  } catch (const std::exception& e) {
    std::cerr << "sph-soak: " << e.what() << "\n";
    return 2;
  }
}
