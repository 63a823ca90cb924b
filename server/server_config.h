// Everything sph-server is told on its command line, as plain values (main.cpp parses them).
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>

#include "security.h"
#include "server_parameters.h"
#include "topics.h"

namespace sph::server {

// --record: the server writes what it publishes to a recording (docs/recording.md).
struct RecordConfig {
  std::string path;              // empty: no recording
  bool mesh = false;             // record surface meshes too (they are then built all along)
  int zstd_level = 0;            // 0: bodies stored as they are
  std::uint64_t size_limit = 0;  // bytes, 0: no limit
};

struct ServerConfig {
  std::string pub_endpoint{net::kDefaultPubEndpoint};  // XPUB: frames, meshes, state
  std::string cmd_endpoint{net::kDefaultCmdEndpoint};  // ROUTER: commands and replies
  bool allow_remote = false;            // binding anything but loopback / ipc:// needs this
  double publish_rate = 30.0;           // particle frames per second, Hz
  int threads = 0;                      // OpenMP threads for the simulation; 0: the OpenMP default
  bool realtime = false;                // pace the simulated time to the wall clock
  std::size_t max_particles = 500'000;  // memory bound: larger particle counts are refused
  // Messages queued per subscriber before the publish socket drops frames for it: a slow viewer
  // loses frames instead of slowing the simulation, and memory stays bounded.
  int subscriber_queue = 16;
  bool start_paused = false;
  int max_pending_commands = 64;  // commands waiting for the simulation thread, beyond: refused
  // CURVE keys and allow-lists (common/security.h): who may watch, who may steer.
  net::ServerSecurityOptions security;
  // The server table's starting values (scene file, --set); `set` changes them while it runs.
  ServerParameters parameters;
  // Where the mesh files of scenes sent over the network must lie (scene_loader.h, confined):
  // the folder of the --scene file, else the working directory ("").
  std::string scene_dir;
  RecordConfig record;
};

// Refuses (with a message naming the endpoint) an endpoint that would serve other machines when
// allow_remote is false. Loopback tcp, ipc:// and inproc:// are local.
void check_endpoint_is_local(const std::string& endpoint);
bool endpoint_is_local(const std::string& endpoint);

}  // namespace sph::server
