#include "mesh_worker.h"

#include <omp.h>

#include <chrono>
#include <iostream>

#include "compact_frame.h"
#include "frame_builder.h"
#include "topics.h"
#include "wire_encode.h"

namespace sph::server {

double build_mesh(const MeshSnapshot& s, SurfaceMesher& mesher, SurfaceMesh& out) {
  const auto t0 = std::chrono::steady_clock::now();
  mesher.build(s.positions.data(), s.positions.size() / 3, s.settings, out);
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

MeshWorker::MeshWorker(Send send, int omp_threads, Build build)
    : send_(std::move(send)),
      build_(build ? std::move(build) : Build(build_mesh)),
      omp_threads_(omp_threads) {
  thread_ = std::thread([this] { run(); });
}

MeshWorker::~MeshWorker() {
  {
    std::lock_guard lock(mutex_);
    stop_ = true;
  }
  wake_.notify_all();
  thread_.join();
}

bool MeshWorker::idle() const {
  std::lock_guard lock(mutex_);
  return !busy_;
}

bool MeshWorker::submit() {
  {
    std::lock_guard lock(mutex_);
    if (busy_) return false;
    busy_ = true;
  }
  wake_.notify_one();
  return true;
}

void MeshWorker::wait_idle() {
  std::unique_lock lock(mutex_);
  done_.wait(lock, [this] { return !busy_; });
}

void MeshWorker::run() {
  // OpenMP's team size belongs to the calling thread: the mesher's team is this thread's.
  if (omp_threads_ > 0) omp_set_num_threads(omp_threads_);
  std::unique_lock lock(mutex_);
  while (true) {
    wake_.wait(lock, [this] { return stop_ || busy_; });
    if (busy_) {
      // The snapshot is this thread's until busy_ is cleared; the simulation thread does not
      // touch it meanwhile (it fills it only while idle()).
      lock.unlock();
      build_and_send();
      lock.lock();
      busy_ = false;
      done_.notify_all();
    }
    if (stop_) return;
  }
}

void MeshWorker::build_and_send() {
  const MeshSnapshot& s = snapshot_;
  double ms = 0;
  try {
    ms = build_(s, mesher_, mesh_);
  } catch (const std::exception& e) {
    // Out of memory or a bug in one build: this mesh is lost, the simulation goes on, and the
    // next due mesh is tried afresh.
    std::cerr << "sph-server: surface mesh of frame " << s.frame << " failed: " << e.what()
              << std::endl;
    return;
  }
  if (s.generation != generation_.load()) {
    stale_.fetch_add(1);  // the scene was restarted or replaced while this mesh was built
    return;
  }
  last_ms_.store(ms);
  if (s.plain) {
    frame_.Clear();
    frame_.set_protocol_version(net::kProtocolVersion);
    frame_.set_frame(s.frame);
    frame_.set_sim_time(s.sim_time);
    net::fill_mesh(mesh_, frame_);
    net::fill_orientation(s.settings.orientation, *frame_.mutable_orientation());
    frame_.set_mesh_ms(ms);
    send_(s.generation, net::kTopicMesh, serialise(frame_));
  }
  if (s.compact) {
    // Encoded here, once for every subscriber of the compact mesh.
    compact_.Clear();
    compact_.set_frame(s.frame);
    compact_.set_sim_time(s.sim_time);
    net::fill_orientation(s.settings.orientation, *compact_.mutable_orientation());
    for (int k = 0; k < 3; ++k) compact_.add_box_size(s.settings.box_size[k]);
    compact_.set_mesh_ms(ms);
    net::encode_compact_mesh(mesh_.vertices, mesh_.normals, mesh_.indices, s.settings.grid_spacing,
                             compact_);
    send_(s.generation, net::kTopicCompactMesh, serialise(compact_));
  }
  frames_.fetch_add(1);
}

}  // namespace sph::server
