// Compact particle frames from the real server: the same particles as the float32 frame of the
// same publish tick within the grid's error, every rate divider at its rate, and the existing
// topics unchanged beside them.
#include <gtest/gtest.h>

#include <cmath>
#include <map>

#include "compact_frame.h"
#include "e2e_util.h"

namespace sph::test {
namespace {

using Clock = std::chrono::steady_clock;

// Largest world-axis error of a compact frame's positions: the grid step the server uses
// (position_step of the box and the particle spacing, twice the radius) halved, times sqrt(3).
float error_bound(const v1::ParticleFrame& f) {
  const net::BoxFrame box = net::box_of(f.box_size(), f.orientation());
  return net::position_error_bound(box, net::position_step(box, 2 * f.particle_radius()));
}

float largest_difference(const std::string& a, const std::string& b) {
  EXPECT_EQ(a.size(), b.size());
  float worst = 0;
  for (std::size_t i = 0; i + 4 <= std::min(a.size(), b.size()); i += 4) {
    float x, y;
    std::memcpy(&x, a.data() + i, 4);
    std::memcpy(&y, b.data() + i, 4);
    worst = std::max(worst, std::abs(x - y));
  }
  return worst;
}

// Frames of two topics published at the same tick, by sequence; until `pairs` ticks have both.
std::map<std::uint64_t, std::map<std::string, v1::ParticleFrame>> paired(net::Subscriber& sub,
                                                                         const std::string& a,
                                                                         const std::string& b,
                                                                         int pairs) {
  std::map<std::uint64_t, std::map<std::string, v1::ParticleFrame>> by_seq;
  int complete = 0;
  const auto deadline = Clock::now() + std::chrono::seconds(10);
  while (complete < pairs && Clock::now() < deadline) {
    auto m = sub.poll(Millis(50));
    if (!m || !m->particles()) continue;
    EXPECT_EQ(m->compact, m->topic.starts_with(net::kTopicCompactPrefix)) << m->topic;
    auto& slot = by_seq[m->particles()->sequence()];
    slot[m->topic] = *m->particles();
    if (slot.count(a) && slot.count(b)) ++complete;
  }
  std::erase_if(by_seq, [&](const auto& kv) { return !kv.second.count(a) || !kv.second.count(b); });
  return by_seq;
}

TEST(ServerCompact, CompactPositionsMatchTheFloatFrameWithinTheGridError) {
  ServerProcess server(kServerBin, small_server({"--rate", "30"}));
  zmq::context_t ctx;
  net::Subscriber sub(ctx, server.pub(), 64);
  const std::string compact = net::compact_topic(false, 1);
  sub.subscribe(net::kTopicParticles);
  sub.subscribe(compact);
  const auto frames = paired(sub, std::string(net::kTopicParticles), compact, 5);
  ASSERT_GE(frames.size(), 5u) << sub.last_drop_reason();
  for (const auto& [seq, forms] : frames) {
    const auto& plain = forms.at(std::string(net::kTopicParticles));
    const auto& packed = forms.at(compact);
    ASSERT_EQ(packed.particle_count(), plain.particle_count());
    EXPECT_EQ(packed.frame(), plain.frame());
    EXPECT_TRUE(packed.speed().empty());
    const float bound = error_bound(plain);
    EXPECT_GT(bound, 0);
    EXPECT_LE(largest_difference(packed.positions(), plain.positions()), bound) << "tick " << seq;
  }
  EXPECT_EQ(sub.dropped(), 0u) << sub.last_drop_reason();
}

TEST(ServerCompact, EachDividerGetsEveryNthTickAndSpeedsWithinALevel) {
  ServerProcess server(kServerBin, small_server({"--rate", "40"}));
  zmq::context_t ctx;
  net::Subscriber sub(ctx, server.pub(), 64);
  const std::string every4 = net::compact_topic(true, 4);
  sub.subscribe(net::kTopicParticlesSpeed);
  sub.subscribe(every4);
  const auto frames = paired(sub, std::string(net::kTopicParticlesSpeed), every4, 4);
  ASSERT_GE(frames.size(), 4u) << sub.last_drop_reason();
  std::uint64_t previous = 0;
  for (const auto& [seq, forms] : frames) {
    EXPECT_EQ(seq % 4, 0u) << "a /4 frame off its ticks";
    if (previous) EXPECT_EQ(seq - previous, 4u) << "a /4 frame missing";
    previous = seq;
    const auto& plain = forms.at(std::string(net::kTopicParticlesSpeed));
    const auto& packed = forms.at(every4);
    ASSERT_EQ(packed.speed().size(), plain.speed().size());
    float top = 0;
    for (std::size_t i = 0; i < plain.speed().size(); i += 4) {
      float v;
      std::memcpy(&v, plain.speed().data() + i, 4);
      top = std::max(top, v);
    }
    EXPECT_LE(largest_difference(packed.speed(), plain.speed()), top / 510 + 1e-6f);
    EXPECT_LE(largest_difference(packed.positions(), plain.positions()), error_bound(plain));
  }
}

TEST(ServerCompact, OldTopicsCarryWhatTheyAlwaysDidAndTheStateNamesTheFormat) {
  ServerProcess server(kServerBin, small_server({"--rate", "30"}));
  zmq::context_t ctx;
  net::CommandClient client(ctx, server.cmd());
  const auto state = client.get_state();
  ASSERT_TRUE(state.ok()) << state.error;
  EXPECT_EQ(state.state.compact_format_version(), net::kCompactFormatVersion);

  // A subscriber to the "particles/" prefix (a recorder, the Python client) next to a compact
  // viewer: it gets the float32 topics only, the viewer its compact one only.
  net::Subscriber old_style(ctx, server.pub(), 64);
  old_style.subscribe("particles/");
  net::Subscriber viewer(ctx, server.pub(), 64);
  viewer.subscribe(net::compact_topic(false, 2));
  int old_frames = 0, viewer_frames = 0;
  const auto deadline = Clock::now() + std::chrono::seconds(3);
  while (Clock::now() < deadline) {
    while (auto m = old_style.poll(Millis(10))) {
      EXPECT_TRUE(m->topic.starts_with("particles/")) << m->topic;
      EXPECT_FALSE(m->compact);
      ++old_frames;
    }
    while (auto m = viewer.poll(Millis(0))) {
      EXPECT_EQ(m->topic, net::compact_topic(false, 2));
      EXPECT_TRUE(m->compact);
      ++viewer_frames;
    }
  }
  EXPECT_GT(old_frames, 10);
  EXPECT_GT(viewer_frames, 5);
  EXPECT_EQ(viewer.dropped(), 0u) << viewer.last_drop_reason();
}

}  // namespace
}  // namespace sph::test

namespace sph::test {
namespace {

// The compact mesh: encoded on the mesh worker from the same build as the float32 mesh, so a
// subscriber to both gets the same meshes, the compact one smaller and within its bounds.
TEST(ServerCompact, CompactMeshesMatchTheFloatMeshOfTheSameBuild) {
  ServerProcess server(kServerBin,
                       small_server({"--set", "particle_count=2000", "--set", "mesh_rate=10"}));
  zmq::context_t ctx;
  net::CommandClient client(ctx, server.cmd());
  const auto st = client.get_state();
  ASSERT_TRUE(st.ok()) << st.error;
  EXPECT_EQ(st.state.compact_mesh_format_version(), net::kCompactMeshFormatVersion);
  net::Subscriber sub(ctx, server.pub(), 64);
  sub.subscribe(net::kTopicMesh);
  sub.subscribe(net::kTopicCompactMesh);
  std::map<std::uint64_t, net::Published> plain, compact;
  std::optional<std::uint64_t> both;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(30);
  while (!both && std::chrono::steady_clock::now() < deadline) {
    auto m = sub.poll(Millis(100));
    if (!m || !m->mesh()) continue;
    const std::uint64_t f = m->mesh()->frame();
    (m->compact ? compact : plain).insert_or_assign(f, *m);
    if (plain.count(f) && compact.count(f)) both = f;
  }
  ASSERT_TRUE(both) << plain.size() << " float meshes, " << compact.size() << " compact";
  EXPECT_EQ(sub.dropped(), 0u) << sub.last_drop_reason();
  const v1::MeshFrame& a = *plain[*both].mesh();
  const v1::MeshFrame& b = *compact[*both].mesh();
  ASSERT_EQ(a.vertex_count(), b.vertex_count());
  ASSERT_EQ(a.triangle_count(), b.triangle_count());
  EXPECT_EQ(a.indices(), b.indices());
  const auto* va = reinterpret_cast<const float*>(a.vertices().data());
  const auto* vb = reinterpret_cast<const float*>(b.vertices().data());
  float worst = 0;
  for (std::size_t i = 0; i < 3 * a.vertex_count(); ++i)
    worst = std::max(worst, std::abs(va[i] - vb[i]));
  // Grid step spacing / 64 of a mesh cell (mesh_spacing h/2 = one particle spacing at h = 2d).
  const float box_edge = st.state.box_size(0);
  EXPECT_LE(worst, box_edge / 1000) << "vertex error";
  EXPECT_GT(worst, 0.0f) << "the compact vertices are exactly the float ones: not quantized?";
  EXPECT_LT(compact[*both].bytes * 3, plain[*both].bytes)
      << compact[*both].bytes << " compact bytes against " << plain[*both].bytes;
}

}  // namespace
}  // namespace sph::test
