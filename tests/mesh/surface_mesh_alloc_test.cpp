// A steady stream of meshes allocates nothing: the workspace and the output keep their buffers.
// This executable replaces the global allocation functions to count calls (test instrumentation,
// the one global counter in it is why it is not part of mesh_tests).
#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <new>
#include <random>

#include "mesh_checks.h"
#include "sph/surface_mesh.h"

namespace {
std::atomic<std::size_t> g_allocations{0};
}  // namespace

void* operator new(std::size_t size) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  if (void* p = std::malloc(size ? size : 1)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept {
  std::free(p);
}
void operator delete(void* p, std::size_t) noexcept {
  std::free(p);
}

namespace sph {
namespace {

TEST(SurfaceMeshAllocation, SteadyStateAllocatesNothing) {
  SurfaceMeshSettings s;
  s.support_radius = 0.04f;
  s.spacing = 0.02f;
  s.grid_spacing = 0.02f;
  // Two frames of a moving fluid: a ball and a jittered copy of it.
  const auto a = test::lattice_ball({0, 0, 0}, 0.2f, s.spacing);
  auto b = a;
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> jitter(-0.004f, 0.004f);
  for (float& x : b) x += jitter(rng);

  SurfaceMesher mesher;
  SurfaceMesh mesh;
  for (int warm = 0; warm < 2; ++warm) {
    mesher.build(a.data(), a.size() / 3, s, mesh);
    mesher.build(b.data(), b.size() / 3, s, mesh);
  }
  const std::size_t before = g_allocations.load();
  for (int frame = 0; frame < 4; ++frame)
    mesher.build((frame % 2 ? b : a).data(), a.size() / 3, s, mesh);
  const std::size_t allocations = g_allocations.load() - before;
  EXPECT_GT(mesh.triangle_count(), 0u);
  EXPECT_EQ(allocations, 0u);
}

}  // namespace
}  // namespace sph
