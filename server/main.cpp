// sph-server: the headless SPH fluid server. Parses the command line (CLI11 lives only in this
// file: it compiles slowly), builds the scene, binds, prints where it listens, and runs until
// SIGINT or SIGTERM.
#include <pthread.h>
#include <CLI/CLI.hpp>
#include <chrono>
#include <csignal>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <map>

#include "protobuf_log.h"
#include "scene_loader.h"
#include "security_cli.h"
#include "server.h"
#include "wire_encode.h"

int main(int argc, char** argv) {
  sph::server::install_protobuf_log_limiter();
  sph::server::ServerConfig config;
  std::string scene_path;
  std::vector<std::string> overrides;
  bool start_paused = false;

  CLI::App app{
      "sph-server: steps an SPH fluid (Mueller, Charypar & Gross 2003) and publishes it "
      "over ZeroMQ.\nPrints 'listening pub=ENDPOINT cmd=ENDPOINT' once bound. Stops "
      "cleanly on SIGINT/SIGTERM (exit code 0); exit code 1 on a bad scene, option or "
      "endpoint."};
  app.add_option("--scene", scene_path,
                 "scene file (JSON); default: the built-in dam break (under DFSPH)")
      ->check(CLI::ExistingFile);
  app.add_option("--pub", config.pub_endpoint,
                 "publish endpoint (frames, meshes, state); port * picks a free one")
      ->capture_default_str();
  app.add_option("--cmd", config.cmd_endpoint, "command endpoint; port * picks a free one")
      ->capture_default_str();
  app.add_flag("--allow-remote", config.allow_remote,
               "allow endpoints that other machines can reach (default: loopback and ipc:// only)");
  app.add_option("--rate", config.publish_rate, "particle frames per second, Hz")
      ->check(CLI::Range(0.1, 1000.0))
      ->capture_default_str();
  app.add_option("--threads", config.threads, "simulation threads (0: OpenMP default)")
      ->check(CLI::Range(0, 1024))
      ->capture_default_str();
  app.add_flag("--realtime", config.realtime, "pace simulated time to the wall clock");
  app.add_option("--max-particles", config.max_particles,
                 "memory limit: larger particle counts are refused")
      ->check(CLI::Range(1, 1'000'000))
      ->capture_default_str();
  app.add_option("--subscriber-queue", config.subscriber_queue,
                 "messages queued per subscriber before frames are dropped for it")
      ->check(CLI::Range(1, 10'000))
      ->capture_default_str();
  app.add_option("--set", overrides, "override a parameter of the scene: name=value (repeatable)");
  app.add_flag("--paused", start_paused, "start paused (resume with 'sphctl resume')");
  sph::net::add_server_security_options(app, config.security);
  double record_limit_mb = 0;
  app.add_option("--record", config.record.path,
                 "write what the server publishes to this file (docs/recording.md); a recording "
                 "that fails is reported and the server goes on");
  app.add_flag("--record-mesh", config.record.mesh, "record surface meshes too (built all along)");
  app.add_option("--record-zstd", config.record.zstd_level,
                 "compress recorded messages with zstd at this level (0: off)")
      ->check(CLI::Range(0, 19))
      ->capture_default_str();
  app.add_option("--record-limit", record_limit_mb,
                 "end the recording before the file passes this many MB (0: no limit)")
      ->check(CLI::Range(0.0, 1e9));
  CLI11_PARSE(app, argc, argv);
  config.record.size_limit = static_cast<std::uint64_t>(record_limit_mb * 1e6);

  // Signals are taken by sigwait below, in this thread only: block them before any thread starts
  // so that the server's threads inherit the mask.
  sigset_t signals;
  sigemptyset(&signals);
  sigaddset(&signals, SIGINT);
  sigaddset(&signals, SIGTERM);
  pthread_sigmask(SIG_BLOCK, &signals, nullptr);

  try {
    sph::SceneDesc scene = scene_path.empty()
                               ? sph::builtin_scene()
                               : sph::load_scene_file(scene_path, &config.parameters);
    if (!overrides.empty()) {
      std::map<std::string, double> values;
      auto err = sph::server::parse_assignments(overrides, values);
      if (!err) err = sph::server::apply_values(values, scene.params, config.parameters);
      if (err) throw std::runtime_error("--set " + *err);
    }
    config.start_paused = start_paused;
    if (!scene_path.empty())
      config.scene_dir = std::filesystem::path(scene_path).parent_path().string();
    sph::server::Server server(scene, config);
    server.start();
    std::cout << "listening pub=" << server.pub_endpoint() << " cmd=" << server.cmd_endpoint()
              << " scene=" << scene.name << std::endl;
    std::cerr << "sph-server: security: " << server.security_description() << std::endl;
    int signal = 0;
    sigwait(&signals, &signal);
    // A stop within a second: a step of a large scene can take longer, and is then abandoned
    // (nothing of it is kept anyway).
    if (!server.stop(std::chrono::milliseconds(800))) {
      std::cout << "stopped on signal " << signal << " (step in progress abandoned)" << std::endl;
      std::_Exit(0);
    }
    std::cout << "stopped on signal " << signal << std::endl;
  } catch (const std::exception& e) {
    std::cerr << "sph-server: " << e.what() << std::endl;
    return 1;
  }
  return 0;
}
