// Surface meshes are built only while someone subscribes to them.
#include <gtest/gtest.h>

#include <thread>

#include "e2e_util.h"

namespace sph::test {
namespace {

TEST(ServerMesh, MeshesOnlyWhileSomeoneSubscribes) {
  ServerProcess server(kServerBin, small_server({"--set", "mesh_rate=20"}));
  zmq::context_t ctx;
  net::Subscriber frames(ctx, server.pub());
  frames.subscribe(net::kTopicParticles);

  // Nobody wants meshes: none are made, for a good while.
  ASSERT_TRUE(wait_for_frame(frames));
  std::this_thread::sleep_for(Millis(600));
  frames.drain_latest();
  auto f = wait_for_frame(frames);
  ASSERT_TRUE(f);
  EXPECT_EQ(f->particles()->stats().mesh_frames(), 0u);
  EXPECT_EQ(f->particles()->stats().mesh_ms(), 0.0);

  // A mesh subscriber gets meshes with triangles and consistent arrays (the subscriber checks
  // counts and indices).
  {
    net::Subscriber meshes(ctx, server.pub());
    meshes.subscribe(net::kTopicMesh);
    int received = 0;
    for (int i = 0; i < 3; ++i) {
      auto m = wait_for(meshes, [](const net::Published& p) { return p.mesh() != nullptr; });
      ASSERT_TRUE(m) << "no mesh frame " << i;
      EXPECT_GT(m->mesh()->triangle_count(), 0u);
      EXPECT_GT(m->mesh()->vertex_count(), 0u);
      ++received;
    }
    EXPECT_EQ(received, 3);
    EXPECT_EQ(meshes.dropped(), 0u) << meshes.last_drop_reason();
    auto g = wait_for(frames, [](const net::Published& p) {
      return p.particles() && p.particles()->stats().mesh_frames() >= 3;
    });
    ASSERT_TRUE(g);
    EXPECT_GT(g->particles()->stats().mesh_ms(), 0.0);
  }

  // The mesh subscriber left: mesh_ms returns to 0 and the count stops growing.
  auto idle = wait_for(frames, [](const net::Published& p) {
    return p.particles() && p.particles()->stats().mesh_ms() == 0.0;
  });
  ASSERT_TRUE(idle) << "mesh still being built after its subscriber left";
  const std::uint64_t made = idle->particles()->stats().mesh_frames();
  std::this_thread::sleep_for(Millis(500));
  frames.drain_latest();
  auto later = wait_for_frame(frames);
  ASSERT_TRUE(later);
  EXPECT_EQ(later->particles()->stats().mesh_frames(), made);
}

}  // namespace
}  // namespace sph::test
