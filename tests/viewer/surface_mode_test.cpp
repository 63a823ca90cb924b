// Window-free parts of the surface mode: the drawing-mode cycle Tab follows, the surface settings
// in world units at a frame's particle spacing, and the pass-time summary --pass-times prints.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "draw_mode.h"
#include "pass_times.h"
#include "surface_style.h"

namespace sph::viewer {
namespace {

TEST(DrawMode, TabCyclesParticlesSurfaceMesh) {
  const DrawModeSupport all;
  EXPECT_EQ(next_draw_mode(DrawMode::particles, all), DrawMode::surface);
  EXPECT_EQ(next_draw_mode(DrawMode::surface, all), DrawMode::mesh);
  EXPECT_EQ(next_draw_mode(DrawMode::mesh, all), DrawMode::particles);
  EXPECT_EQ(all.list(), "particles, surface, mesh");
}

TEST(DrawMode, ModesTheGpuCannotDrawAreSkipped) {
  const DrawModeSupport no_surface{.surface = false};
  EXPECT_EQ(next_draw_mode(DrawMode::particles, no_surface), DrawMode::mesh);
  EXPECT_EQ(next_draw_mode(DrawMode::mesh, no_surface), DrawMode::particles);
  EXPECT_FALSE(no_surface.can_draw(DrawMode::surface));
  EXPECT_TRUE(no_surface.can_draw(DrawMode::mesh));
  EXPECT_EQ(no_surface.list(), "particles, mesh");
}

TEST(DrawMode, NamesRoundTrip) {
  for (DrawMode m : kDrawModes) EXPECT_EQ(parse_draw_mode(to_string(m)), m);
  EXPECT_EQ(parse_draw_mode("water"), std::nullopt);
}

TEST(SurfaceStyle, LengthsFollowTheParticleSpacing) {
  const SurfaceStyle style;
  const SurfaceWorldStyle coarse = to_world(style, 0.02f);
  const SurfaceWorldStyle fine = to_world(style, 0.005f);
  EXPECT_FLOAT_EQ(coarse.spacing, 0.04f);
  EXPECT_FLOAT_EQ(coarse.smoothing_sigma, style.smoothing_radius * 0.04f);
  EXPECT_FLOAT_EQ(coarse.sphere_radius, style.sphere_scale * 0.02f);
  EXPECT_FLOAT_EQ(coarse.depth_sigma / fine.depth_sigma, 4.0f);
  EXPECT_FLOAT_EQ(fine.scattering_per_m / coarse.scattering_per_m, 4.0f);
  EXPECT_EQ(coarse.iterations, style.smoothing_iterations);
  EXPECT_GT(style.smoothing_iterations, 0);
  EXPECT_GT(style.smoothing_radius, 0.0f);
}

TEST(SurfaceStyle, RedIsAbsorbedMostByBlueWater) {
  const SurfaceWorldStyle w = to_world(SurfaceStyle{}, 0.01f);
  EXPECT_GT(w.absorption_per_m[0], w.absorption_per_m[1]);
  EXPECT_GT(w.absorption_per_m[1], w.absorption_per_m[2]);
  EXPECT_GT(w.absorption_per_m[2], 0.0f);
}

TEST(SurfaceStyle, AFrameWithoutARadiusStillGetsFiniteSizes) {
  for (float r : {0.0f, -1.0f, std::numeric_limits<float>::quiet_NaN()}) {
    const SurfaceWorldStyle w = to_world(SurfaceStyle{}, r);
    EXPECT_GT(w.sphere_radius, 0.0f);
    EXPECT_TRUE(std::isfinite(w.smoothing_sigma));
    EXPECT_GT(w.depth_sigma, 0.0f);
  }
}

TEST(PassTimes, MinMedianMaxPerPassInFirstSeenOrder) {
  PassTimes t;
  for (double ms : {3.0, 1.0, 2.0}) t.add("depth", ms);
  for (double ms : {4.0, 8.0}) t.add("shading", ms);
  t.add("depth", 10.0);
  const auto s = t.summary();
  ASSERT_EQ(s.size(), 2u);
  EXPECT_EQ(s[0].pass, "depth");
  EXPECT_EQ(s[0].frames, 4u);
  EXPECT_DOUBLE_EQ(s[0].min_ms, 1.0);
  EXPECT_DOUBLE_EQ(s[0].median_ms, 2.5);
  EXPECT_DOUBLE_EQ(s[0].max_ms, 10.0);
  EXPECT_EQ(s[1].pass, "shading");
  EXPECT_DOUBLE_EQ(s[1].median_ms, 6.0);
}

}  // namespace
}  // namespace sph::viewer
