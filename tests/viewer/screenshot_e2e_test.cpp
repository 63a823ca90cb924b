// The real sph-viewer against a real sph-server with no display (SDL_VIDEODRIVER=offscreen):
// its screenshot must show the cube's edges where the camera projection puts them, turned by the
// frame's orientation, and blue particle pixels exactly where the particles are; in the surface
// mode, water over the same pixels without the sprites' bumps.
#include <gtest/gtest.h>
#include <stb_image.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <map>
#include <memory>
#include <numbers>
#include <vector>

#include "camera.h"
#include "client.h"
#include "colours.h"
#include "commands.h"
#include "frame_geometry.h"
#include "test_support.h"
#include "topics.h"

namespace sph::viewer {
namespace {

using namespace std::chrono_literals;

constexpr int kWidth = 640;
constexpr int kHeight = 400;

struct Image {
  int width = 0, height = 0;
  std::vector<std::uint8_t> rgb;
  const std::uint8_t* at(int x, int y) const { return &rgb[(std::size_t(y) * width + x) * 3]; }
};

Image load_png(const std::string& path) {
  Image img;
  int channels = 0;
  std::uint8_t* data = stbi_load(path.c_str(), &img.width, &img.height, &channels, 3);
  if (!data) return img;
  img.rgb.assign(data, data + std::size_t(img.width) * img.height * 3);
  stbi_image_free(data);
  return img;
}

// Particle blue, lit or in shadow, possibly under the cube's faint glass tint; never the grey
// background, the white edges or the glass over the background.
bool is_particle_blue(const std::uint8_t* p) {
  return p[2] > p[0] + 40 && p[2] > p[1] + 20;
}

bool is_edge_colour(const std::uint8_t* p) {
  for (int k = 0; k < 3; ++k)
    if (std::abs(int(p[k]) - int(std::lround(kEdgeColour[k] * 255))) > 40) return false;
  return true;
}

// The latest particle frame the server publishes (it keeps publishing while paused).
v1::ParticleFrame fetch_frame(const std::string& pub) {
  zmq::context_t context;
  net::Subscriber sub(context, pub);
  sub.subscribe(net::kTopicParticles);
  std::optional<v1::ParticleFrame> frame;
  test::eventually([&] { return frame.has_value(); }, 15s,
                   [&] {
                     if (auto msg = sub.poll(100ms))
                       if (const auto* f = msg->particles()) frame = *f;
                   });
  if (!frame) throw std::runtime_error("no particle frame from " + pub);
  return *frame;
}

// Runs the viewer to a screenshot with its default camera and no UI.
Image screenshot(const test::ServerEndpoints& e, const test::TempDir& dir,
                 const std::vector<std::string>& extra = {}) {
  const std::string png = (dir.path() / "shot.png").string();
  std::vector<std::string> args{"--pub",
                                e.pub,
                                "--cmd",
                                e.cmd,
                                "--frames",
                                "5",
                                "--screenshot",
                                png,
                                "--hide-ui",
                                "--width",
                                std::to_string(kWidth),
                                "--height",
                                std::to_string(kHeight)};
  args.insert(args.end(), extra.begin(), extra.end());
  test::ChildProcess viewer(SPH_VIEWER_BIN, args,
                            test::ChildOptions{.env = {{"SDL_VIDEODRIVER", "offscreen"}}});
  const auto code = viewer.wait(60s);
  EXPECT_EQ(code, std::optional<int>(0)) << viewer.output();
  return load_png(png);
}

struct Projected {
  Eigen::Vector2f pixel;
  float diameter;
};

std::vector<Projected> project_particles(const v1::ParticleFrame& f, const Camera& camera) {
  const Eigen::Matrix4f proj = camera.projection(float(kWidth) / kHeight);
  const Eigen::Matrix4f vp = proj * camera.view();
  std::vector<float> xyz(f.particle_count() * 3);
  std::memcpy(xyz.data(), f.positions().data(), xyz.size() * sizeof(float));
  std::vector<Projected> out;
  for (std::size_t i = 0; i < f.particle_count(); ++i) {
    const ScreenPoint s =
        project_to_pixels({xyz[3 * i], xyz[3 * i + 1], xyz[3 * i + 2]}, vp, kWidth, kHeight);
    out.push_back({s.pixel, sphere_diameter_px(f.particle_radius(), proj, s.clip_w, kHeight)});
  }
  return out;
}

// Pixels that some particle's sprite may cover: each disc plus a pixel and a half for rounding,
// its radius scaled by `grow` first.
std::vector<bool> particle_mask(const std::vector<Projected>& particles, float grow = 1) {
  std::vector<bool> mask(std::size_t(kWidth) * kHeight, false);
  for (const auto& p : particles) {
    const float r = grow * std::max(p.diameter, 1.0f) / 2 + 1.5f;
    for (int y = int(p.pixel.y() - r); y <= int(p.pixel.y() + r) + 1; ++y)
      for (int x = int(p.pixel.x() - r); x <= int(p.pixel.x() + r) + 1; ++x) {
        if (x < 0 || y < 0 || x >= kWidth || y >= kHeight) continue;
        if ((Eigen::Vector2f(x + 0.5f, y + 0.5f) - p.pixel).norm() <= r)
          mask[std::size_t(y) * kWidth + x] = true;
      }
  }
  return mask;
}

// Of the samples along the 12 edges that no particle can hide, the fraction drawn in the edge
// colour (within one pixel), and how many samples that was.
std::pair<double, int> edge_hits(const Image& img, const Eigen::Quaternionf& orientation,
                                 const Eigen::Vector3f& box_size, const std::vector<bool>& mask,
                                 const Camera& camera) {
  const Eigen::Matrix4f vp = camera.projection(float(kWidth) / kHeight) * camera.view();
  int tested = 0, hit = 0;
  for (int a = 0; a < 8; ++a)
    for (int b = a + 1; b < 8; ++b) {
      const int differ = a ^ b;
      if (differ != 1 && differ != 2 && differ != 4) continue;  // not an edge
      const auto corner = [&](int k) {
        const Eigen::Vector3f unit(k & 1 ? 1.f : -1.f, k & 2 ? 1.f : -1.f, k & 4 ? 1.f : -1.f);
        return Eigen::Vector3f(orientation * (0.5f * box_size.cwiseProduct(unit)));
      };
      for (int s = 1; s < 20; ++s) {
        const float t = s / 20.0f;
        const auto p = project_to_pixels((1 - t) * corner(a) + t * corner(b), vp, kWidth, kHeight);
        const int x = int(p.pixel.x()), y = int(p.pixel.y());
        if (x < 2 || y < 2 || x >= kWidth - 2 || y >= kHeight - 2) continue;
        bool hidden = false, found = false;
        for (int dy = -2; dy <= 2; ++dy)
          for (int dx = -2; dx <= 2; ++dx) hidden |= mask[std::size_t(y + dy) * kWidth + x + dx];
        if (hidden) continue;
        for (int dy = -1; dy <= 1; ++dy)
          for (int dx = -1; dx <= 1; ++dx) found |= is_edge_colour(img.at(x + dx, y + dy));
        ++tested;
        hit += found;
      }
    }
  return {tested ? double(hit) / tested : 0.0, tested};
}

TEST(ViewerScreenshot, ShowsTheCubesEdgesAndBlueParticlesWhereTheyAre) {
  auto server = test::start_server({"--scene", test::test_scene(), "--paused"});
  const v1::ParticleFrame frame = fetch_frame(server.endpoints.pub);
  ASSERT_GT(frame.particle_count(), 100u);
  test::TempDir dir;
  const Image img = screenshot(server.endpoints, dir);
  ASSERT_EQ(img.width, kWidth);
  ASSERT_EQ(img.height, kHeight);

  const Camera camera;  // the viewer's default camera
  const auto particles = project_particles(frame, camera);
  const auto mask = particle_mask(particles);

  // Blue at the particles: nearly every particle's centre pixel shows a particle (the front
  // edges of the cube may cross a few).
  int blue_centres = 0;
  for (const auto& p : particles)
    blue_centres += is_particle_blue(img.at(int(p.pixel.x()), int(p.pixel.y())));
  EXPECT_GT(blue_centres, 0.95 * particles.size());

  // And nowhere else.
  int blue_outside = 0, blue_inside = 0, inside = 0;
  for (int y = 0; y < kHeight; ++y)
    for (int x = 0; x < kWidth; ++x) {
      const bool m = mask[std::size_t(y) * kWidth + x];
      const bool blue = is_particle_blue(img.at(x, y));
      inside += m;
      blue_inside += m && blue;
      blue_outside += !m && blue;
    }
  EXPECT_EQ(blue_outside, 0);
  EXPECT_GT(blue_inside, 0.5 * inside);

  // The edges where the projection puts them.
  const auto [fraction, tested] = edge_hits(img, orientation_from_wire(frame.orientation()),
                                            box_size_from_wire(frame.box_size()), mask, camera);
  EXPECT_GT(tested, 100);
  EXPECT_GT(fraction, 0.95);
  // The background stays the background in a corner.
  const std::uint8_t* corner = img.at(3, 3);
  EXPECT_NEAR(corner[0], kBackgroundColour[0] * 255, 3);
  EXPECT_NEAR(corner[2], kBackgroundColour[2] * 255, 3);
}

// The static body's colour (colours.h), lit or in shadow: warm, its blue about 0.64 of its red.
bool is_static_body(const std::uint8_t* p) {
  return p[0] > 30 && p[2] > 0.45 * p[0] && p[2] < 0.8 * p[0] && p[1] < p[0];
}
// The kinematic body's orange: its blue about 0.2 of its red.
bool is_kinematic_body(const std::uint8_t* p) {
  return p[0] > 50 && p[2] < 0.4 * p[0] && p[1] < p[0];
}

// Of the points of a grid over `count` x `count` of a body's face (given by its centre and two
// half-edge vectors, world frame), those no particle can hide, and how many of them show `colour`.
std::pair<int, int> face_hits(const Image& img, const Eigen::Vector3f& centre,
                              const Eigen::Vector3f& u, const Eigen::Vector3f& v,
                              const std::vector<bool>& mask, const Camera& camera,
                              bool (*colour)(const std::uint8_t*), int count = 7) {
  const Eigen::Matrix4f vp = camera.projection(float(kWidth) / kHeight) * camera.view();
  int tested = 0, hit = 0;
  for (int i = 0; i < count; ++i)
    for (int j = 0; j < count; ++j) {
      // Inset from the face's edges, where the cube's edge lines and rounding may fall.
      const float a = 0.7f * (2.0f * i / (count - 1) - 1), b = 0.7f * (2.0f * j / (count - 1) - 1);
      const auto p = project_to_pixels(centre + a * u + b * v, vp, kWidth, kHeight);
      const int x = int(p.pixel.x()), y = int(p.pixel.y());
      if (x < 0 || y < 0 || x >= kWidth || y >= kHeight || mask[std::size_t(y) * kWidth + x])
        continue;
      ++tested;
      hit += colour(img.at(x, y));
    }
  return {tested, hit};
}

TEST(ViewerScreenshot, DrawsTheScenesBodyAndAnAddedBodyWhereTheFramesPutIt) {
  // The dam break onto a box (scenes/dam_break_obstacle.json), paused at its start, with a
  // kinematic sphere added over the network and then moved.
  const std::string scene = std::string(SPH_SCENES_DIR) + "/dam_break_obstacle.json";
  auto server = test::start_server({"--scene", scene, "--paused", "--set", "particle_count=3000"});
  const Eigen::Vector3f first_at(0.25f, 0.35f, 0.0f), moved_to(0.0f, 0.1f, 0.2f);
  {
    zmq::context_t context;
    net::CommandClient client(context, server.endpoints.cmd, 10000ms);
    v1::Body ball;
    ball.set_shape("sphere");
    ball.set_kind("kinematic");
    ball.set_radius(0.08);
    for (int k = 0; k < 3; ++k) ball.add_position(first_at[k]);
    const auto added = client.add_body(ball);
    ASSERT_TRUE(added.ok()) << added.error;
    net::commands::BodyMotion motion;
    motion.position = {moved_to.x(), moved_to.y(), moved_to.z()};
    const auto moved = client.send(net::commands::move_body(added.body_id, motion));
    ASSERT_TRUE(moved.ok()) << moved.error;
  }
  const v1::ParticleFrame frame = fetch_frame(server.endpoints.pub);
  ASSERT_EQ(frame.bodies_size(), 2);
  test::TempDir dir;
  const Image img = screenshot(server.endpoints, dir);
  ASSERT_EQ(img.width, kWidth);
  const Camera camera;
  const auto mask = particle_mask(project_particles(frame, camera));

  // The box (half extents [0.08, 0.15, 0.2] at [0.2, -0.35, 0]): its front face towards the
  // camera, and its top, which the camera sees from 20 degrees above.
  const Eigen::Vector3f box_at(0.2f, -0.35f, 0.0f);
  auto [tested, hit] = face_hits(img, box_at + Eigen::Vector3f(0, 0, 0.2f), {0.08f, 0, 0},
                                 {0, 0.15f, 0}, mask, camera, is_static_body);
  EXPECT_GT(tested, 30);
  EXPECT_GT(hit, 0.9 * tested) << hit << " of " << tested << " front-face points";
  std::tie(tested, hit) = face_hits(img, box_at + Eigen::Vector3f(0, 0.15f, 0), {0.08f, 0, 0},
                                    {0, 0, 0.2f}, mask, camera, is_static_body);
  EXPECT_GT(hit, 0.9 * tested) << hit << " of " << tested << " top-face points";

  // The sphere where the frames put it, not where it was added; seen face on, a disc.
  const Eigen::Vector3f towards_eye = (camera.eye() - moved_to).normalized();
  const Eigen::Vector3f u = 0.08f * camera.right(), v = 0.08f * towards_eye.cross(camera.right());
  std::tie(tested, hit) =
      face_hits(img, moved_to, 0.6f * u, 0.6f * v, mask, camera, is_kinematic_body);
  EXPECT_GT(tested, 30);
  EXPECT_GT(hit, 0.9 * tested) << hit << " of " << tested << " points on the moved sphere";
  std::tie(tested, hit) =
      face_hits(img, first_at, 0.6f * u, 0.6f * v, mask, camera, is_kinematic_body);
  EXPECT_EQ(hit, 0) << "the sphere is still drawn where it was added";

  // Nothing warm far from both bodies: a corner of the picture and the empty upper right box.
  EXPECT_FALSE(is_static_body(img.at(3, 3)) || is_kinematic_body(img.at(3, 3)));
  std::tie(tested, hit) = face_hits(img, {0.3f, 0.3f, -0.3f}, {0.1f, 0, 0}, {0, 0.1f, 0}, mask,
                                    camera, is_kinematic_body);
  EXPECT_EQ(hit, 0);
}

TEST(ViewerScreenshot, TheSurfaceMeshIsDrawnOverTheFluidOnlyWhenSwitchedOn) {
  auto server = test::start_server({"--scene", test::test_scene(), "--paused"});
  const v1::ParticleFrame frame = fetch_frame(server.endpoints.pub);
  const Camera camera;
  const auto particles = project_particles(frame, camera);
  test::TempDir dir;

  // Particles hidden and no mesh: nothing blue at all.
  const Image empty = screenshot(server.endpoints, dir, {"--no-particles"});
  ASSERT_EQ(empty.width, kWidth);
  int blue_empty = 0;
  for (int y = 0; y < kHeight; ++y)
    for (int x = 0; x < kWidth; ++x) blue_empty += is_particle_blue(empty.at(x, y));
  EXPECT_EQ(blue_empty, 0);

  // The mesh alone: the fluid's surface covers the particles' centres, and stays within a few
  // particle radii of them (the iso-surface lies about a radius outside the outer centres).
  const Image mesh = screenshot(server.endpoints, dir, {"--no-particles", "--mesh"});
  ASSERT_EQ(mesh.width, kWidth);
  int covered = 0;
  for (const auto& p : particles)
    covered += is_particle_blue(mesh.at(int(p.pixel.x()), int(p.pixel.y())));
  EXPECT_GT(covered, 0.95 * particles.size());
  const auto near_fluid = particle_mask(particles, 6.0f);
  int blue_far = 0;
  for (int y = 0; y < kHeight; ++y)
    for (int x = 0; x < kWidth; ++x)
      blue_far += !near_fluid[std::size_t(y) * kWidth + x] && is_particle_blue(mesh.at(x, y));
  EXPECT_EQ(blue_far, 0);
}

TEST(ViewerScreenshot, TheCubeIsTurnedByTheFramesOrientation) {
  // Few particles: the steps that turn the box then take little time.
  auto server =
      test::start_server({"--scene", test::test_scene(), "--paused", "--set", "rotation_speed=6",
                          "--set", "time_step=0.02", "--set", "particle_count=500"});
  {
    zmq::context_t context;
    net::CommandClient client(context, server.endpoints.cmd, 60000ms);
    const auto r = client.step(8);
    ASSERT_TRUE(r.ok()) << r.error;
  }
  // Frames after the steps carry the turned box.
  v1::ParticleFrame frame;
  ASSERT_TRUE(test::eventually(
      [&] {
        frame = fetch_frame(server.endpoints.pub);
        return frame.frame() >= 8;
      },
      20s));
  const Eigen::Quaternionf q = orientation_from_wire(frame.orientation());
  const float angle = 2 * std::acos(std::min(1.0f, std::abs(q.w())));
  // Far enough from a quarter turn that the turned cube cannot look like the upright one.
  const float quarter = std::numbers::pi_v<float> / 2;
  ASSERT_GT(std::abs(std::remainder(angle, quarter)), 0.2f) << "angle " << angle;

  test::TempDir dir;
  const Image img = screenshot(server.endpoints, dir);
  ASSERT_EQ(img.width, kWidth);
  const Camera camera;
  const auto mask = particle_mask(project_particles(frame, camera));
  const Eigen::Vector3f size = box_size_from_wire(frame.box_size());
  const auto [turned, tested] = edge_hits(img, q, size, mask, camera);
  const auto [upright, tested_upright] =
      edge_hits(img, Eigen::Quaternionf::Identity(), size, mask, camera);
  EXPECT_GT(tested, 50);
  EXPECT_GT(turned, 0.95);
  EXPECT_LT(upright, 0.5) << "the edges are where an unturned cube would be";
}

// Pixels within `radius_px` of the 12 edges of the box (where lines cross the fluid's picture).
std::vector<bool> near_box_edges(const Eigen::Quaternionf& orientation,
                                 const Eigen::Vector3f& box_size, const Camera& camera,
                                 float radius_px) {
  const Eigen::Matrix4f vp = camera.projection(float(kWidth) / kHeight) * camera.view();
  std::vector<bool> mask(std::size_t(kWidth) * kHeight, false);
  const auto corner = [&](int k) {
    const Eigen::Vector3f unit(k & 1 ? 1.f : -1.f, k & 2 ? 1.f : -1.f, k & 4 ? 1.f : -1.f);
    return Eigen::Vector3f(orientation * (0.5f * box_size.cwiseProduct(unit)));
  };
  const int r = int(std::ceil(radius_px));
  for (int a = 0; a < 8; ++a)
    for (int b = a + 1; b < 8; ++b) {
      const int differ = a ^ b;
      if (differ != 1 && differ != 2 && differ != 4) continue;
      for (int s = 0; s <= 400; ++s) {
        const float t = s / 400.0f;
        const auto p = project_to_pixels((1 - t) * corner(a) + t * corner(b), vp, kWidth, kHeight);
        for (int dy = -r; dy <= r; ++dy)
          for (int dx = -r; dx <= r; ++dx) {
            const int x = int(p.pixel.x()) + dx, y = int(p.pixel.y()) + dy;
            if (x >= 0 && y >= 0 && x < kWidth && y < kHeight)
              mask[std::size_t(y) * kWidth + x] = true;
          }
      }
    }
  return mask;
}

std::vector<bool> blue_pixels(const Image& img) {
  std::vector<bool> mask(std::size_t(kWidth) * kHeight, false);
  for (int y = 0; y < kHeight; ++y)
    for (int x = 0; x < kWidth; ++x)
      mask[std::size_t(y) * kWidth + x] = is_particle_blue(img.at(x, y));
  return mask;
}

double luminance(const std::uint8_t* p) {
  return 0.299 * p[0] + 0.587 * p[1] + 0.114 * p[2];
}

// Local intensity variation: the mean over the `region` of how far a pixel's luminance is from
// the mean of its four neighbours (a discrete Laplacian), in 8-bit steps.
double local_variation(const Image& img, const std::vector<bool>& region) {
  double sum = 0;
  int n = 0;
  for (int y = 1; y < kHeight - 1; ++y)
    for (int x = 1; x < kWidth - 1; ++x) {
      if (!region[std::size_t(y) * kWidth + x]) continue;
      const double around = 0.25 * (luminance(img.at(x - 1, y)) + luminance(img.at(x + 1, y)) +
                                    luminance(img.at(x, y - 1)) + luminance(img.at(x, y + 1)));
      sum += std::abs(luminance(img.at(x, y)) - around);
      ++n;
    }
  return n ? sum / n : 0.0;
}

TEST(ViewerScreenshot, TheSurfaceModeCoversTheFluidAndIsSmoothWhereTheSpritesAreBumpy) {
  // A paused server: both pictures show the same frame.
  auto server = test::start_server({"--scene", test::test_scene(), "--paused"});
  const v1::ParticleFrame frame = fetch_frame(server.endpoints.pub);
  ASSERT_GT(frame.particle_count(), 100u);
  test::TempDir dir;
  const Image sprites = screenshot(server.endpoints, dir);
  const Image surface = screenshot(server.endpoints, dir, {"--surface"});
  ASSERT_EQ(sprites.width, kWidth);
  ASSERT_EQ(surface.width, kWidth);

  const Camera camera;
  const auto particles = project_particles(frame, camera);
  const auto sprite_blue = blue_pixels(sprites);
  const auto surface_blue = blue_pixels(surface);
  // The surface's spheres are a little larger than the particles' (SurfaceStyle::sphere_scale).
  const auto near_fluid = particle_mask(particles, 1.5f);
  int sprite_count = 0, both = 0, outside = 0;
  for (std::size_t i = 0; i < sprite_blue.size(); ++i) {
    sprite_count += sprite_blue[i];
    both += sprite_blue[i] && surface_blue[i];
    outside += surface_blue[i] && !near_fluid[i];
  }
  RecordProperty("sprite_pixels", std::to_string(sprite_count));
  RecordProperty("covered_pixels", std::to_string(both));
  RecordProperty("pixels_outside", std::to_string(outside));
  ASSERT_GT(sprite_count, 2000);
  EXPECT_GE(both, 0.9 * sprite_count) << "the surface leaves out part of the fluid";
  EXPECT_LE(outside, 0.002 * sprite_count) << "the surface spills beyond the fluid";

  // Inside the fluid (blue in both pictures three pixels around, away from the box's edges):
  // the sprites' shading varies from pixel to pixel, the surface's hardly.
  const auto edges = near_box_edges(orientation_from_wire(frame.orientation()),
                                    box_size_from_wire(frame.box_size()), camera, 4);
  std::vector<bool> inside(sprite_blue.size(), false);
  int inside_count = 0;
  for (int y = 3; y < kHeight - 3; ++y)
    for (int x = 3; x < kWidth - 3; ++x) {
      bool all = !edges[std::size_t(y) * kWidth + x];
      for (int dy = -3; dy <= 3 && all; ++dy)
        for (int dx = -3; dx <= 3 && all; ++dx) {
          const std::size_t j = std::size_t(y + dy) * kWidth + x + dx;
          all = sprite_blue[j] && surface_blue[j];
        }
      inside[std::size_t(y) * kWidth + x] = all;
      inside_count += all;
    }
  ASSERT_GT(inside_count, 1000);
  const double bumpy = local_variation(sprites, inside);
  const double smooth = local_variation(surface, inside);
  RecordProperty("sprite_variation", std::to_string(bumpy));
  RecordProperty("surface_variation", std::to_string(smooth));
  EXPECT_GT(bumpy, 4.0) << "the sprite picture is not bumpy: the measure sees nothing";
  EXPECT_LT(smooth * 5, bumpy) << "sprites " << bumpy << ", surface " << smooth;
}

TEST(ViewerScreenshot, AViewerWithNothingBeyondGl33CoreSaysWhichModesItDraws) {
  auto server = test::start_server({"--scene", test::test_scene(), "--paused"});
  test::TempDir dir;
  const std::string png = (dir.path() / "gl33.png").string();
  const std::vector<std::string> args{"--pub",
                                      server.endpoints.pub,
                                      "--cmd",
                                      server.endpoints.cmd,
                                      "--frames",
                                      "3",
                                      "--screenshot",
                                      png,
                                      "--hide-ui",
                                      "--width",
                                      std::to_string(kWidth),
                                      "--height",
                                      std::to_string(kHeight),
                                      "--surface"};
  // Mesa's software renderer held to OpenGL 3.3 core, GLSL 3.30 and the extensions of 2010.
  const std::map<std::string, std::string> gl33{{"SDL_VIDEODRIVER", "offscreen"},
                                                {"MESA_GL_VERSION_OVERRIDE", "3.3"},
                                                {"MESA_GLSL_VERSION_OVERRIDE", "330"},
                                                {"MESA_EXTENSION_MAX_YEAR", "2010"}};
  {
    test::ChildProcess viewer(SPH_VIEWER_BIN, args, test::ChildOptions{.env = gl33});
    ASSERT_EQ(viewer.wait(60s), std::optional<int>(0)) << viewer.output();
    // The overrides hold only for Mesa; another driver is still asked for 3.3 core alone.
    if (viewer.output().find("Mesa") != std::string::npos)
      EXPECT_NE(viewer.output().find(" 3.3 "), std::string::npos) << viewer.output();
    EXPECT_NE(viewer.output().find("can draw particles, surface, mesh"), std::string::npos)
        << viewer.output();
    const Image img = load_png(png);
    ASSERT_EQ(img.width, kWidth);
    int blue = 0;
    for (int y = 0; y < kHeight; ++y)
      for (int x = 0; x < kWidth; ++x) blue += is_particle_blue(img.at(x, y));
    EXPECT_GT(blue, 1000);
  }
  // Without renderable float textures the surface mode is not offered: the viewer says so and
  // draws the particles instead.
  std::vector<std::string> no_float = args;
  no_float.push_back("--no-float-targets");
  test::ChildProcess viewer(SPH_VIEWER_BIN, no_float, test::ChildOptions{.env = gl33});
  ASSERT_EQ(viewer.wait(60s), std::optional<int>(0)) << viewer.output();
  EXPECT_NE(viewer.output().find("can draw particles, mesh\n"), std::string::npos)
      << viewer.output();
  EXPECT_NE(viewer.output().find("no surface mode: cannot render into float textures"),
            std::string::npos)
      << viewer.output();
  EXPECT_NE(viewer.output().find("drawing particles"), std::string::npos) << viewer.output();
  const Image img = load_png(png);
  ASSERT_EQ(img.width, kWidth);
  int blue = 0;
  for (int y = 0; y < kHeight; ++y)
    for (int x = 0; x < kWidth; ++x) blue += is_particle_blue(img.at(x, y));
  EXPECT_GT(blue, 1000);
}

TEST(ViewerScreenshot, WorksUnderXvfbToo) {
  const std::string xvfb_run = "/usr/bin/xvfb-run";
  if (!std::filesystem::exists(xvfb_run)) GTEST_SKIP() << "xvfb-run is not installed";
  auto server = test::start_server({"--scene", test::test_scene(), "--paused"});
  test::TempDir dir;
  const std::string png = (dir.path() / "xvfb.png").string();
  test::ChildProcess viewer(
      xvfb_run,
      {"-a", SPH_VIEWER_BIN, "--pub", server.endpoints.pub, "--cmd", server.endpoints.cmd,
       "--frames", "3", "--screenshot", png, "--hide-ui", "--width", std::to_string(kWidth),
       "--height", std::to_string(kHeight)},
      test::ChildOptions{.env = {{"SDL_VIDEODRIVER", "x11"}}});
  ASSERT_EQ(viewer.wait(60s), std::optional<int>(0)) << viewer.output();
  const Image img = load_png(png);
  ASSERT_EQ(img.width, kWidth);
  int blue = 0;
  for (int y = 0; y < kHeight; ++y)
    for (int x = 0; x < kWidth; ++x) blue += is_particle_blue(img.at(x, y));
  EXPECT_GT(blue, 1000);
}

TEST(ViewerScreenshot, WithoutAServerItStillWritesThePictureAndSaysSo) {
  test::TempDir dir;
  const std::string png = (dir.path() / "none.png").string();
  test::ChildProcess viewer(
      SPH_VIEWER_BIN,
      {"--pub", "ipc://" + (dir.path() / "pub").string(), "--cmd",
       "ipc://" + (dir.path() / "cmd").string(), "--frames", "2", "--screenshot", png, "--wait",
       "1", "--width", "320", "--height", "200"},
      test::ChildOptions{.env = {{"SDL_VIDEODRIVER", "offscreen"}}});
  EXPECT_EQ(viewer.wait(30s), std::optional<int>(2)) << viewer.output();
  EXPECT_NE(viewer.output().find("no particle frame arrived"), std::string::npos);
  const Image img = load_png(png);
  EXPECT_EQ(img.width, 320);
  EXPECT_EQ(img.height, 200);
}

TEST(ViewerCommandLine, HelpAndBadOptions) {
  test::ChildProcess help(SPH_VIEWER_BIN, {"--help"});
  EXPECT_EQ(help.wait(10s), std::optional<int>(0));
  EXPECT_NE(help.output().find("--screenshot"), std::string::npos);
  EXPECT_NE(help.output().find("--surface"), std::string::npos);
  EXPECT_NE(help.output().find("particles -> surface -> mesh"), std::string::npos) << help.output();

  test::ChildProcess bad_name(SPH_VIEWER_BIN, {"--frames", "1", "--screenshot", "out.jpg"});
  EXPECT_NE(bad_name.wait(10s), std::optional<int>(0));
  EXPECT_NE(bad_name.output().find(".png"), std::string::npos) << bad_name.output();

  test::ChildProcess both(SPH_VIEWER_BIN, {"--server", "localhost", "--pub", "tcp://a:1"});
  EXPECT_NE(both.wait(10s), std::optional<int>(0));
  EXPECT_NE(both.output().find("excludes"), std::string::npos) << both.output();
}

}  // namespace
}  // namespace sph::viewer
