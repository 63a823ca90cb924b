// The mesh worker (server/mesh_worker.h): builds beside the thread that submits, one build at a
// time, and never publishes a mesh of a snapshot older than the current scene generation.
#include "mesh_worker.h"

#include <gtest/gtest.h>

#include <chrono>
#include <future>
#include <mutex>
#include <string>
#include <vector>

#include "sph.pb.h"
#include "topics.h"

namespace sph::server {
namespace {

struct Sent {
  std::uint64_t generation;
  std::string topic;
  std::string body;
};

// Records what the worker sends (called on the worker thread).
struct Outbox {
  std::mutex mutex;
  std::vector<Sent> sent;
  MeshWorker::Send sender() {
    return [this](std::uint64_t g, std::string_view topic, zmq::message_t body) {
      std::lock_guard lock(mutex);
      sent.push_back({g, std::string(topic), body.to_string()});
    };
  }
  std::vector<Sent> take() {
    std::lock_guard lock(mutex);
    return std::move(sent);
  }
};

// A build that waits until the test releases it, so the test sees the worker mid-build.
struct Gate {
  std::promise<void> started, release;
  std::shared_future<void> released{release.get_future().share()};
  MeshWorker::Build build() {
    return [this](const MeshSnapshot&, SurfaceMesher&, SurfaceMesh& out) {
      started.set_value();
      released.wait();
      out.vertices = {0, 0, 0, 1, 0, 0, 0, 1, 0};
      out.normals = {0, 0, 1, 0, 0, 1, 0, 0, 1};
      out.indices = {0, 1, 2};
      return 1.5;
    };
  }
};

void fill(MeshWorker& worker, std::uint64_t generation, std::uint64_t frame) {
  MeshSnapshot& s = worker.snapshot();
  s.generation = generation;
  s.frame = frame;
  s.sim_time = 0.01 * static_cast<double>(frame);
  s.positions = {0, 0, 0};
}

TEST(MeshWorker, BuildsWhileTheSubmitterGoesOnAndOneAtATime) {
  Outbox outbox;
  Gate gate;
  MeshWorker worker(outbox.sender(), 1, gate.build());
  worker.set_generation(1);
  ASSERT_TRUE(worker.idle());
  fill(worker, 1, 42);
  ASSERT_TRUE(worker.submit());  // returns while the build waits at the gate
  gate.started.get_future().wait();
  EXPECT_FALSE(worker.idle());
  EXPECT_FALSE(worker.submit()) << "a second build was accepted while one runs";
  EXPECT_TRUE(outbox.take().empty());

  gate.release.set_value();
  worker.wait_idle();
  const auto sent = outbox.take();
  ASSERT_EQ(sent.size(), 1u);
  EXPECT_EQ(sent[0].generation, 1u);
  EXPECT_EQ(sent[0].topic, net::kTopicMesh);
  v1::MeshFrame frame;
  ASSERT_TRUE(frame.ParseFromString(sent[0].body));
  EXPECT_EQ(frame.frame(), 42u);  // the snapshot's frame, not a later one
  EXPECT_EQ(frame.triangle_count(), 1u);
  EXPECT_EQ(frame.mesh_ms(), 1.5);
  EXPECT_EQ(frame.protocol_version(), net::kProtocolVersion);
  EXPECT_EQ(worker.frames(), 1u);
  EXPECT_EQ(worker.last_ms(), 1.5);
}

TEST(MeshWorker, SnapshotOfAnEarlierSceneIsNeverPublished) {
  Outbox outbox;
  Gate gate;
  MeshWorker worker(outbox.sender(), 1, gate.build());
  worker.set_generation(3);
  fill(worker, 3, 100);
  ASSERT_TRUE(worker.submit());
  gate.started.get_future().wait();
  worker.set_generation(4);  // a restart while the old particles are meshed
  gate.release.set_value();
  worker.wait_idle();
  EXPECT_TRUE(outbox.take().empty()) << "a mesh of the old scene was published";
  EXPECT_EQ(worker.dropped_stale(), 1u);
  EXPECT_EQ(worker.frames(), 0u);
}

TEST(MeshWorker, MarchingCubesOfASnapshot) {
  // The default build: a block of particles on a lattice gives a closed surface.
  Outbox outbox;
  MeshWorker worker(outbox.sender(), 1);
  worker.set_generation(1);
  MeshSnapshot& s = worker.snapshot();
  s.generation = 1;
  s.frame = 7;
  const float d = 0.02f;
  s.positions.clear();
  for (int i = 0; i < 10; ++i)
    for (int j = 0; j < 10; ++j)
      for (int k = 0; k < 10; ++k)
        s.positions.insert(s.positions.end(), {-0.3f + i * d, -0.3f + j * d, -0.3f + k * d});
  s.settings.spacing = d;
  s.settings.support_radius = 2 * d;
  s.settings.grid_spacing = d;
  s.settings.box_size = {0.8f, 0.8f, 0.8f};
  ASSERT_TRUE(worker.submit());
  worker.wait_idle();
  const auto sent = outbox.take();
  ASSERT_EQ(sent.size(), 1u);
  v1::MeshFrame frame;
  ASSERT_TRUE(frame.ParseFromString(sent[0].body));
  EXPECT_GT(frame.triangle_count(), 100u);
  EXPECT_EQ(frame.vertices().size(), 12u * frame.vertex_count());
  EXPECT_EQ(frame.frame(), 7u);
}

}  // namespace
}  // namespace sph::server
