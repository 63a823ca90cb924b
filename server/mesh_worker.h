// Surface meshes on their own thread (docs/design.md, Threads). The simulation thread copies the
// particle positions and the mesher's settings into the worker's snapshot and steps on; the
// worker runs the marching cubes on that copy and sends the finished mesh frames to the network
// thread over its own socket. One build at a time: the simulation thread offers a snapshot only
// when the worker is idle and a mesh is due, so `mesh_rate` still bounds how often, and a mesher
// slower than `mesh_rate` delivers meshes as fast as it can build them without holding up a step.
//
// A snapshot taken before a restart or a new scene is never published after it: every snapshot
// carries the scene generation it was taken in (SimState::generation), the worker drops a result
// whose generation is no longer the current one, and the network thread drops any that slips
// past that check (thread_msg::kWorkerPublish). Guarded by tests/server/mesh_worker_test.cpp.
#pragma once

#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <functional>
#include <mutex>
#include <string>
#include <string_view>
#include <thread>
#include <vector>
#include <zmq.hpp>

#include "sph.pb.h"
#include "sph/surface_mesh.h"

namespace sph::server {

// What one mesh is built from: a copy of the particles, not the live simulation.
struct MeshSnapshot {
  std::uint64_t generation = 0;  // scene generation the particles belong to
  std::uint64_t frame = 0;
  double sim_time = 0;
  std::vector<float> positions;  // 3 floats per particle, world frame
  SurfaceMeshSettings settings;
  bool plain = true;     // publish the float32 MeshFrame ("mesh")
  bool compact = false;  // publish the compact mesh ("compact/mesh")
};

class MeshWorker {
 public:
  // Builds `out` from the snapshot; returns the build time in ms. The default runs the marching
  // cubes (SurfaceMesher); tests pass one that waits for them.
  using Build = std::function<double(const MeshSnapshot&, SurfaceMesher&, SurfaceMesh& out)>;
  // Hands a finished message to the network thread; called on the worker thread only.
  using Send =
      std::function<void(std::uint64_t generation, std::string_view topic, zmq::message_t body)>;

  // `omp_threads`: the OpenMP team size for the mesher (0: the OpenMP default).
  explicit MeshWorker(Send send, int omp_threads = 0, Build build = {});
  ~MeshWorker();  // finishes the build in progress, then joins
  MeshWorker(const MeshWorker&) = delete;
  MeshWorker& operator=(const MeshWorker&) = delete;

  // True when no build is pending or running: only then may snapshot() be filled.
  bool idle() const;
  // The buffer for the next build, reused between builds so that a steady stream of meshes
  // allocates nothing. Fill it only while idle().
  MeshSnapshot& snapshot() { return snapshot_; }
  // Starts a build of snapshot(); returns false (nothing started) when not idle.
  bool submit();
  // Blocks until idle (tests; the simulation thread never waits).
  void wait_idle();

  // The scene generation in force; results of older snapshots are dropped.
  void set_generation(std::uint64_t generation) { generation_.store(generation); }

  double last_ms() const { return last_ms_.load(); }             // last build, marching cubes
  std::uint64_t frames() const { return frames_.load(); }        // meshes published
  std::uint64_t dropped_stale() const { return stale_.load(); }  // results of older scenes

 private:
  void run();
  void build_and_send();

  Send send_;
  Build build_;
  int omp_threads_;
  MeshSnapshot snapshot_;
  SurfaceMesher mesher_;
  SurfaceMesh mesh_;
  v1::MeshFrame frame_;
  v1::CompactMeshFrame compact_;

  mutable std::mutex mutex_;
  std::condition_variable wake_, done_;
  bool busy_ = false;  // a snapshot is submitted and not yet finished
  bool stop_ = false;
  std::atomic<std::uint64_t> generation_{0};
  std::atomic<double> last_ms_{0};
  std::atomic<std::uint64_t> frames_{0}, stale_{0};
  std::thread thread_;
};

// The marching cubes of a snapshot (MeshWorker's default Build).
double build_mesh(const MeshSnapshot& snapshot, SurfaceMesher& mesher, SurfaceMesh& out);

}  // namespace sph::server
