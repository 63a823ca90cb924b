// Round trips of the compact particle encoding (common/compact_codec.h, common/compact_frame.h) at
// its edges, and refusal of frames that are corrupt, truncated or of another format version.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <random>
#include <vector>

#include "compact_frame.h"
#include "topics.h"

namespace sph::net {
namespace {

BoxFrame make_box(Eigen::Vector3f size, Eigen::Quaternionf q = Eigen::Quaternionf::Identity()) {
  BoxFrame box;
  for (int k = 0; k < 3; ++k) box.size[k] = size[k];
  box.orientation[0] = q.w();
  box.orientation[1] = q.x();
  box.orientation[2] = q.y();
  box.orientation[3] = q.z();
  return box;
}

// Box-frame points (centred on the origin) turned into the world frame.
std::vector<float> to_world(const std::vector<Eigen::Vector3f>& box_points, const BoxFrame& box) {
  const Eigen::Quaternionf q(box.orientation[0], box.orientation[1], box.orientation[2],
                             box.orientation[3]);
  std::vector<float> out;
  for (const auto& p : box_points) {
    const Eigen::Vector3f w = q.normalized() * p;
    out.insert(out.end(), {w.x(), w.y(), w.z()});
  }
  return out;
}

// Decoded positions are within the stated bound of the originals, coordinate by coordinate.
void expect_round_trip(const std::vector<float>& xyz, const BoxFrame& box, float step) {
  const std::string bytes = encode_positions(xyz, box, step);
  std::vector<float> back;
  const auto err = decode_positions(bytes, xyz.size() / 3, box, step, back);
  ASSERT_FALSE(err) << *err;
  ASSERT_EQ(back.size(), xyz.size());
  const float bound = position_error_bound(box, step);
  float worst = 0;
  for (std::size_t i = 0; i < xyz.size(); ++i) worst = std::max(worst, std::abs(back[i] - xyz[i]));
  EXPECT_LE(worst, bound) << xyz.size() / 3 << " particles, step " << step;
}

std::vector<Eigen::Vector3f> wall_points(const Eigen::Vector3f& size) {
  // Every corner, edge midpoint and face centre of the box: the grid's extreme values.
  std::vector<Eigen::Vector3f> pts;
  for (float a : {-0.5f, 0.0f, 0.5f})
    for (float b : {-0.5f, 0.0f, 0.5f})
      for (float c : {-0.5f, 0.0f, 0.5f}) pts.push_back(Eigen::Vector3f(a, b, c).cwiseProduct(size));
  return pts;
}

std::vector<Eigen::Vector3f> random_points(std::size_t n, const Eigen::Vector3f& size,
                                           unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(-0.5f, 0.5f);
  std::vector<Eigen::Vector3f> pts(n);
  for (auto& p : pts) p = Eigen::Vector3f(u(rng), u(rng), u(rng)).cwiseProduct(size);
  return pts;
}

TEST(CompactCodec, ParticlesOnTheWallsComeBackOnTheWalls) {
  const Eigen::Vector3f size(1.0f, 0.6f, 0.35f);
  const BoxFrame box = make_box(size);
  const float step = position_step(box, 0.01f);
  const auto xyz = to_world(wall_points(size), box);
  expect_round_trip(xyz, box, step);
  // On an unrotated box a wall coordinate is a grid end point: back exactly on the wall, never
  // outside it, whatever the step.
  std::vector<float> back;
  ASSERT_FALSE(decode_positions(encode_positions(xyz, box, step), xyz.size() / 3, box, step, back));
  for (std::size_t i = 0; i < back.size(); ++i)
    EXPECT_LE(std::abs(back[i]), 0.5f * size[i % 3] + 1e-6f) << "coordinate " << i;
}

TEST(CompactCodec, RotatedBoxesKeepTheBound) {
  const Eigen::Vector3f size(1.2f, 0.8f, 0.5f);
  int cases = 0;
  for (float angle : {0.3f, 1.0f, 2.5f, 3.14159f}) {
    const std::vector<Eigen::Vector3f> axes{Eigen::Vector3f::UnitX(), Eigen::Vector3f::UnitZ(),
                                            Eigen::Vector3f(1, 2, 3).normalized()};
    for (const Eigen::Vector3f& axis : axes) {
      const BoxFrame box = make_box(size, Eigen::Quaternionf(Eigen::AngleAxisf(angle, axis)));
      auto pts = random_points(2000, size, 7 + cases);
      const auto walls = wall_points(size);
      pts.insert(pts.end(), walls.begin(), walls.end());
      expect_round_trip(to_world(pts, box), box, position_step(box, 0.02f));
      ++cases;
    }
  }
  EXPECT_EQ(cases, 12);
}

TEST(CompactCodec, NoneAndOneParticle) {
  const BoxFrame box = make_box({1, 1, 1});
  expect_round_trip({}, box, 0.001f);
  expect_round_trip({0.123f, -0.4999f, 0.5f}, box, 0.001f);
}

TEST(CompactCodec, TheLargestCountTheServerAllows) {
  // sph-server's default --max-particles (server/server_config.h).
  const std::size_t n = 500'000;
  const Eigen::Vector3f size(1, 1, 1);
  const BoxFrame box = make_box(size, Eigen::Quaternionf(Eigen::AngleAxisf(0.7f, Eigen::Vector3f::UnitY())));
  expect_round_trip(to_world(random_points(n, size, 3), box), box, position_step(box, 0.0125f));
}

TEST(CompactCodec, AStepFinerThanSixteenBitsIsRaisedToTheLimit) {
  const BoxFrame box = make_box({2, 1, 1});
  EXPECT_FLOAT_EQ(position_step(box, 1e-9f), 2.0f / 65535);
  EXPECT_FLOAT_EQ(position_step(box, 0.064f), 0.001f);
  expect_round_trip(to_world(random_points(1000, {2, 1, 1}, 5), box), box, 1e-9f);
}

TEST(CompactCodec, SpeedsRoundTripWithinHalfALevel) {
  std::vector<float> speed{0.0f, 3.2f, 1.0f, 0.5f, 3.2f, 0.01f};
  float max_speed = 0;
  const std::string bytes = encode_speeds(speed, max_speed);
  EXPECT_FLOAT_EQ(max_speed, 3.2f);
  std::vector<float> back;
  ASSERT_FALSE(decode_speeds(bytes, speed.size(), max_speed, back));
  ASSERT_EQ(back.size(), speed.size());
  for (std::size_t i = 0; i < speed.size(); ++i)
    EXPECT_NEAR(back[i], speed[i], max_speed / 510 + 1e-6f) << i;
  EXPECT_FLOAT_EQ(back[1], 3.2f);  // the largest speed is the top level exactly

  // All at rest, and a single particle.
  const std::vector<float> rest(10, 0.0f);
  const std::string rest_bytes = encode_speeds(rest, max_speed);
  ASSERT_FALSE(decode_speeds(rest_bytes, 10, max_speed, back));
  EXPECT_EQ(max_speed, 0.0f);
  for (float s : back) EXPECT_EQ(s, 0.0f);
  const std::string one = encode_speeds(std::vector<float>{2.0f}, max_speed);
  ASSERT_FALSE(decode_speeds(one, 1, max_speed, back));
  EXPECT_FLOAT_EQ(back[0], 2.0f);
}

v1::CompactParticleFrame sample_frame(std::size_t n) {
  v1::ParticleFrame plain;
  plain.set_frame(42);
  plain.set_particle_count(static_cast<std::uint32_t>(n));
  plain.set_sequence(9);
  for (float v : {1.0f, 0.0f, 0.0f, 0.0f}) plain.add_orientation(v);
  for (float v : {1.0f, 1.0f, 1.0f}) plain.add_box_size(v);
  v1::CompactParticleFrame out;
  compact_header(plain, out);
  const auto pts = random_points(n, {1, 1, 1}, 11);
  std::vector<float> speeds(n, 0.5f);
  encode_compact_positions(to_world(pts, box_of(out.box_size(), out.orientation())), 0.01f, out);
  encode_compact_speeds(speeds, out);
  return out;
}

TEST(CompactFrame, DecodesIntoTheFloatLayout) {
  const auto compact = sample_frame(500);
  v1::ParticleFrame plain;
  const auto err = decode_compact_frame(compact, plain);
  ASSERT_FALSE(err) << *err;
  EXPECT_EQ(plain.particle_count(), 500u);
  EXPECT_EQ(plain.positions().size(), 500u * 12);
  EXPECT_EQ(plain.speed().size(), 500u * 4);
  EXPECT_EQ(plain.frame(), 42u);
  EXPECT_EQ(plain.sequence(), 9u);
}

// The error message of decoding `frame`, or "" when it decodes.
std::string refusal(const v1::CompactParticleFrame& frame) {
  v1::ParticleFrame out;
  const auto err = decode_compact_frame(frame, out);
  if (err) {
    EXPECT_EQ(out.positions().size(), 0u) << "a refused frame leaves nothing behind";
  }
  return err.value_or("");
}

TEST(CompactFrame, CorruptTruncatedOrForeignFramesAreRefusedWithAReason) {
  const auto good = sample_frame(2000);
  ASSERT_EQ(refusal(good), "");

  auto truncated = good;
  truncated.mutable_positions()->resize(good.positions().size() / 2);
  {
    const std::string why = refusal(truncated);
    EXPECT_NE(why.find("positions"), std::string::npos) << why;
  }

  auto corrupt = good;  // the bytes after zstd's header flipped
  for (std::size_t i = 12; i < corrupt.positions().size(); i += 7) (*corrupt.mutable_positions())[i] ^= 0x5a;
  EXPECT_NE(refusal(corrupt).find("corrupt"), std::string::npos) << refusal(corrupt);

  auto garbage = good;
  garbage.set_positions("not a zstd frame at all");
  EXPECT_NE(refusal(garbage).find("not a zstd frame"), std::string::npos) << refusal(garbage);

  auto wrong_count = good;
  wrong_count.set_particle_count(1999);
  EXPECT_NE(refusal(wrong_count).find("expected"), std::string::npos) << refusal(wrong_count);

  auto bad_speed = good;
  bad_speed.mutable_speed()->resize(good.speed().size() - 3);
  EXPECT_NE(refusal(bad_speed).find("speed"), std::string::npos) << refusal(bad_speed);

  auto other_version = good;
  other_version.set_format_version(kCompactFormatVersion + 1);
  EXPECT_NE(refusal(other_version).find("format version"), std::string::npos)
      << refusal(other_version);

  auto no_step = good;
  no_step.set_position_step(0);
  EXPECT_NE(refusal(no_step).find("grid step"), std::string::npos) << refusal(no_step);
}

TEST(CompactTopics, NamesParseBackAndNoneIsAPrefixOfAnother) {
  std::vector<std::string> all;
  for (bool speed : {false, true})
    for (int d : kCompactDividers) {
      const std::string t = compact_topic(speed, d);
      bool s = !speed;
      int back = 0;
      ASSERT_TRUE(parse_compact_topic(t, s, back)) << t;
      EXPECT_EQ(s, speed);
      EXPECT_EQ(back, d);
      all.push_back(t);
    }
  for (const std::string& old : {std::string(kTopicParticles), std::string(kTopicParticlesSpeed),
                                 std::string(kTopicMesh), std::string(kTopicState)})
    all.push_back(old);
  for (const auto& a : all)
    for (const auto& b : all)
      if (a != b) EXPECT_FALSE(b.starts_with(a)) << a << " is a prefix of " << b;
  bool s = false;
  int d = 0;
  EXPECT_FALSE(parse_compact_topic("compact/plain/3", s, d));
  EXPECT_FALSE(parse_compact_topic("particles/plain", s, d));
}

}  // namespace
}  // namespace sph::net
