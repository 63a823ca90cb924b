// sph-replay: serves a recording (docs/recording.md) as sph-server would, for sph-viewer, sphctl
// and scripts. CLI11 lives only in this file.
#include <pthread.h>

#include <CLI/CLI.hpp>
#include <csignal>
#include <iostream>
#include <thread>

#include "replay.h"
#include "security_cli.h"

int main(int argc, char** argv) {
  sph::replay::ReplayOptions options;
  std::string file;
  bool allow_remote = false;
  CLI::App app{
      "sph-replay: serves a recording made with sph-server --record or sphctl record on the "
      "server's topics and command protocol.\nCommands: get, pause, resume, step N, seek T, "
      "speed X (sphctl); set, restart and load are refused (this is a replay).\nPrints "
      "'listening pub=ENDPOINT cmd=ENDPOINT' once bound; exit code 1 for a file it cannot "
      "replay."};
  app.add_option("FILE", file, "recording")->required();
  app.add_option("--pub", options.pub_endpoint, "publish endpoint; port * picks a free one")
      ->capture_default_str();
  app.add_option("--cmd", options.cmd_endpoint, "command endpoint; port * picks a free one")
      ->capture_default_str();
  app.add_flag("--allow-remote", allow_remote,
               "allow endpoints that other machines can reach (default: loopback and ipc:// only)");
  app.add_flag("--loop", options.loop, "start again at the end");
  app.add_option("--speed", options.speed, "playback speed (1: as recorded)")
      ->check(CLI::Range(0.01, 100.0))
      ->capture_default_str();
  app.add_flag("--paused", options.start_paused, "start paused on the first frame");
  sph::net::add_server_security_options(app, options.security);
  CLI11_PARSE(app, argc, argv);

  sigset_t signals;
  sigemptyset(&signals);
  sigaddset(&signals, SIGINT);
  sigaddset(&signals, SIGTERM);
  pthread_sigmask(SIG_BLOCK, &signals, nullptr);

  try {
    for (const std::string& ep : {options.pub_endpoint, options.cmd_endpoint})
      if (!allow_remote && !sph::net::is_loopback_endpoint(ep))
        throw std::runtime_error("endpoint " + ep +
                                 " can be reached from other machines: pass --allow-remote");
    sph::rec::RecordingReader recording(file);
    if (recording.protocol_version() != sph::net::kProtocolVersion)
      throw std::runtime_error(file + " was recorded with protocol version " +
                               std::to_string(recording.protocol_version()) +
                               "; this replay speaks " +
                               std::to_string(sph::net::kProtocolVersion));
    if (!recording.complete())
      std::cerr << "sph-replay: " << file << " was not closed cleanly (cut off while recording): "
                << recording.records().size() << " whole records recovered, "
                << recording.dropped_tail_bytes() << " bytes at the end dropped" << std::endl;
    sph::replay::Replay replay(recording, options);
    std::atomic<bool> stop{false};
    std::thread runner([&] { replay.run(stop); });
    const auto& records = recording.records();
    std::cout << "listening pub=" << replay.pub_endpoint() << " cmd=" << replay.cmd_endpoint()
              << " replay=" << file << " records=" << records.size()
              << " frames=" << replay.particle_frames()
              << " seconds=" << records.back().wall_time - records.front().wall_time << std::endl;
    int signal = 0;
    sigwait(&signals, &signal);
    stop.store(true);
    runner.join();
    std::cout << "stopped on signal " << signal << std::endl;
  } catch (const std::exception& e) {
    std::cerr << "sph-replay: " << e.what() << std::endl;
    return 1;
  }
  return 0;
}
