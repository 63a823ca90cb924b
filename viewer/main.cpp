// sph-viewer: connects to an sph-server, draws the fluid, and holds the original program's sliders
// and HUD. The lifecycle follows Dear ImGui's SDL2 + OpenGL3 example: init SDL, GL, ImGui; per
// frame poll events, take network input, build the UI, draw, swap; shut down in reverse order.
#include <SDL.h>
#include <backends/imgui_impl_opengl3.h>
#include <backends/imgui_impl_sdl.h>
#include <imgui.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <thread>

#include "bodies.h"
#include "camera.h"
#include "panel.h"
#include "renderer.h"
#include "screenshot.h"
#include "sdl_window.h"
#include "security_cli.h"
#include "topics.h"
#include "viewer_session.h"

namespace {

using namespace sph::viewer;
using Clock = std::chrono::steady_clock;

struct Options {
  std::string server;
  std::string pub = std::string(sph::net::kDefaultPubEndpoint);
  std::string cmd = std::string(sph::net::kDefaultCmdEndpoint);
  bool fullscreen = false;
  int width = 1280;
  int height = 800;
  int frames = 0;  // 0: run until closed
  std::string screenshot;
  double wait_seconds = 15;
  bool hide_ui = false;
  std::string draw = "particles";
  bool surface = false;
  bool mesh = false;
  bool pass_times = false;
  bool no_float_targets = false;
  bool colour_by_speed = false;
  bool no_particles = false;
  sph::net::ClientSecurityOptions security;  // --curve-key / --server-key
  double max_fps = 60;
  std::string encoding = "compact";
  int every = 1;
  bool fixed_rate = false;
  CameraPose pose;
};

// "tcp://HOST:PORT" with the port of a default endpoint.
std::string on_host(const std::string& host, std::string_view default_endpoint) {
  const std::string d(default_endpoint);
  return "tcp://" + host + d.substr(d.rfind(':'));
}

// Keys held down move the camera smoothly: arrows in the horizontal plane, q/e down and up.
void move_camera(Camera& camera, float seconds) {
  const Uint8* keys = SDL_GetKeyboardState(nullptr);
  Eigen::Vector3f d = Eigen::Vector3f::Zero();
  if (keys[SDL_SCANCODE_LEFT]) d.x() -= 1;
  if (keys[SDL_SCANCODE_RIGHT]) d.x() += 1;
  if (keys[SDL_SCANCODE_UP]) d.z() += 1;
  if (keys[SDL_SCANCODE_DOWN]) d.z() -= 1;
  if (keys[SDL_SCANCODE_Q]) d.y() -= 1;
  if (keys[SDL_SCANCODE_E]) d.y() += 1;
  if (!d.isZero()) camera.move(d, seconds);
}

int run(const Options& o) {
  SessionSettings net;
  net.pub_endpoint = o.server.empty() ? o.pub : on_host(o.server, sph::net::kDefaultPubEndpoint);
  net.cmd_endpoint = o.server.empty() ? o.cmd : on_host(o.server, sph::net::kDefaultCmdEndpoint);
  net.security = sph::net::ClientSecurity(o.security);  // KeyError names the bad file
  net.frames.compact = o.encoding == "compact";
  net.frames.divider = o.every;
  net.frames.auto_rate = !o.fixed_rate;
  ViewerSession session(net);
  Window window({o.width, o.height, o.fullscreen});
  Renderer renderer(o.no_float_targets);
  DrawModeSupport support = renderer.support();
  std::printf("sph-viewer: %s, %s; can draw %s\n",
              reinterpret_cast<const char*>(glGetString(GL_RENDERER)),
              reinterpret_cast<const char*>(glGetString(GL_VERSION)), support.list().c_str());
  if (!support.surface)
    std::printf("sph-viewer: no surface mode: %s\n", renderer.surface_unavailable().c_str());

  DrawMode mode = o.surface ? DrawMode::surface
                  : o.mesh  ? DrawMode::mesh
                            : parse_draw_mode(o.draw).value_or(DrawMode::particles);
  if (!support.can_draw(mode)) {
    std::printf("sph-viewer: cannot draw the %s mode here; drawing particles\n",
                std::string(to_string(mode)).c_str());
    mode = DrawMode::particles;
  }
  std::fflush(stdout);
  DisplayToggles toggles;
  toggles.mode = mode;
  toggles.show_particles = !o.no_particles;
  toggles.colour_by_speed = o.colour_by_speed;
  session.set_draw_mode(toggles.mode);
  session.set_colour_by_speed(toggles.colour_by_speed);
  PassTimes pass_times;
  Camera camera({}, o.pose);
  std::uint64_t uploaded_particles = 0, uploaded_mesh = 0;

  const auto started = Clock::now();
  auto last_frame = started;
  std::optional<Clock::time_point> first_particles;
  int frames_rendered = 0, frames_counted = 0;
  // Figures printed in --frames mode: frames drawn with particles on screen, the time they took
  // without the frame cap's sleep, and the uploads.
  int frames_with_particles = 0, uploads = 0;
  double work_seconds = 0, upload_seconds = 0;
  bool dragging = false, quit = false;
  ConnectionState connection = ConnectionState::connecting;
  // A body picked with the mouse follows it (bodies.h, BodyDrag); the moves go to the server as
  // commands, so every viewer sees them. `mouse` is in drawable pixels.
  std::optional<BodyDrag> body_drag;
  Eigen::Vector2f mouse(0, 0);
  bool mouse_moved = false, drag_moving = false;
  auto last_drag = started;
  std::uint64_t uploaded_body_shapes = 0;
  const auto mouse_ray = [&](const Eigen::Vector2f& pixel) {
    int w = 0, h = 0;
    window.drawable_size(w, h);
    return pick_ray(camera.view(), camera.projection(h > 0 ? float(w) / h : 1.0f), pixel, w, h);
  };
  const auto to_drawable = [&](int x, int y) {
    int ww = 0, wh = 0, w = 0, h = 0;
    SDL_GetWindowSize(window.get(), &ww, &wh);
    window.drawable_size(w, h);
    return Eigen::Vector2f((x + 0.5f) * w / std::max(ww, 1), (y + 0.5f) * h / std::max(wh, 1));
  };

  while (!quit) {
    const auto now = Clock::now();
    const float seconds = std::chrono::duration<float>(now - last_frame).count();
    last_frame = now;

    SDL_Event e;
    while (SDL_PollEvent(&e)) {
      ImGui_ImplSDL2_ProcessEvent(&e);
      const ImGuiIO& io = ImGui::GetIO();
      if (e.type == SDL_QUIT) quit = true;
      if (e.type == SDL_KEYDOWN && !io.WantCaptureKeyboard) {
        switch (e.key.keysym.sym) {
          case SDLK_ESCAPE:
            quit = true;
            break;
          case SDLK_TAB:
            toggles.mode = next_draw_mode(toggles.mode, support);
            break;
          case SDLK_F6:
            window.toggle_fullscreen();
            break;
          case SDLK_SPACE:
          case SDLK_p:
            session.toggle_pause();
            break;
          default:
            break;
        }
      }
      if (e.type == SDL_MOUSEBUTTONDOWN && e.button.button == SDL_BUTTON_LEFT &&
          !io.WantCaptureMouse) {
        // On a movable body (and allowed to steer): drag it; anywhere else: orbit the camera.
        mouse = to_drawable(e.button.x, e.button.y);
        const Eigen::Quaternionf box = renderer.box_orientation();
        const auto pick =
            session.may_steer() ? pick_body(mouse_ray(mouse), session.bodies(), box) : std::nullopt;
        for (const BodyModel& b : session.bodies())
          if (pick && b.id == pick->id)
            body_drag.emplace(*pick, b, camera.forward(), box, renderer.box_size());
        last_drag = now;
        mouse_moved = drag_moving = false;
        dragging = !body_drag;
      }
      if (e.type == SDL_MOUSEBUTTONUP && e.button.button == SDL_BUTTON_LEFT) {
        dragging = false;
        if (body_drag) {
          // Let go: the body stays where it was put, at rest.
          if (auto target = body_drag->update(mouse_ray(mouse), 0.0f))
            session.move_body(body_drag->id(), target->position, Eigen::Vector3f::Zero());
          body_drag.reset();
        }
      }
      if (e.type == SDL_MOUSEMOTION && body_drag) {
        mouse = to_drawable(e.motion.x, e.motion.y);
        mouse_moved = true;
      }
      if (e.type == SDL_MOUSEMOTION && dragging)
        camera.orbit(static_cast<float>(e.motion.xrel), static_cast<float>(e.motion.yrel));
      if (e.type == SDL_MOUSEWHEEL && !io.WantCaptureMouse)
        camera.zoom(static_cast<float>(e.wheel.y));
    }
    if (!ImGui::GetIO().WantCaptureKeyboard) move_camera(camera, seconds);

    if (body_drag) {
      // Once a frame: the drag's velocity over the frame, not over one mouse event. A mouse held
      // still for a moment stops the body there.
      const float dt = std::chrono::duration<float>(now - last_drag).count();
      if (mouse_moved || (drag_moving && dt > 0.05f)) {
        if (auto target = body_drag->update(mouse_ray(mouse), dt)) {
          session.move_body(body_drag->id(), target->position,
                            mouse_moved ? target->velocity : Eigen::Vector3f::Zero());
          drag_moving = mouse_moved;
        }
        last_drag = now;
        mouse_moved = false;
      }
    }
    session.update(now);
    connection = session.connection(now);
    if (session.body_shapes_generation() != uploaded_body_shapes) {
      renderer.set_body_shapes(session.bodies());
      uploaded_body_shapes = session.body_shapes_generation();
    }
    if (body_drag && !session.may_steer()) body_drag.reset();
    if (session.particle_generation() != uploaded_particles && session.particles()) {
      const auto upload_start = Clock::now();
      renderer.upload_particles(*session.particles());
      upload_seconds += std::chrono::duration<double>(Clock::now() - upload_start).count();
      ++uploads;
      uploaded_particles = session.particle_generation();
      if (!first_particles) first_particles = now;
    }
    if (!session.mesh_visible()) {
      renderer.clear_mesh();
    } else if (session.mesh_generation() != uploaded_mesh && session.mesh()) {
      renderer.upload_mesh(*session.mesh());
      uploaded_mesh = session.mesh_generation();
    }

    int w = 0, h = 0;
    window.drawable_size(w, h);
    DrawSettings draw;
    draw.view = camera.view();
    draw.projection = camera.projection(h > 0 ? static_cast<float>(w) / h : 1.0f);
    draw.viewport_width = w;
    draw.viewport_height = h;
    draw.mode = toggles.mode;
    draw.show_particles = toggles.show_particles;
    draw.surface = toggles.surface;
    draw.bodies = &session.bodies();
    draw.dragged_body = body_drag ? body_drag->id() : 0;
    // Pass times count the frames that have particles to draw.
    renderer.set_pass_times(o.pass_times && first_particles ? &pass_times : nullptr);
    renderer.draw(draw);
    if (support.surface && !renderer.support().surface) {
      std::printf("sph-viewer: the surface mode stopped: %s; can draw %s\n",
                  renderer.surface_unavailable().c_str(), renderer.support().list().c_str());
      std::fflush(stdout);
      support = renderer.support();
      if (!support.can_draw(toggles.mode)) toggles.mode = DrawMode::particles;
    }

    ImGui_ImplOpenGL3_NewFrame();
    ImGui_ImplSDL2_NewFrame();
    ImGui::NewFrame();
    if (!o.hide_ui) {
      // The cube's centre is the world origin, so the eye is already relative to it.
      // Speeds are drawn, and received, in the particles and mesh modes only.
      const bool speeds = session.colour_by_speed() && toggles.mode != DrawMode::surface;
      draw_hud(session, {ImGui::GetIO().Framerate, camera.eye(), connection,
                         speeds ? renderer.speed_scale() : 0.0f, toggles.mode});
      draw_connection_banner(session, connection);
      toggles = draw_panel(session, toggles, support);
      draw_bodies_panel(session, body_drag ? body_drag->id() : 0);
    }
    ImGui::Render();
    ImGui_ImplOpenGL3_RenderDrawData(ImGui::GetDrawData());
    session.set_draw_mode(toggles.mode);
    session.set_colour_by_speed(toggles.colour_by_speed);

    ++frames_rendered;
    // In screenshot mode frames count once particles (and the mesh, when shown) are on screen,
    // or once waiting is over.
    const bool waited_out = std::chrono::duration<double>(now - started).count() > o.wait_seconds;
    // Bodies count as on screen once the State gave the shape of every body the frame poses.
    bool bodies_known = true;
    if (const auto* f = session.particles())
      for (const auto& pose : f->bodies())
        bodies_known &= std::any_of(session.bodies().begin(), session.bodies().end(),
                                    [&](const BodyModel& b) { return b.id == pose.id(); });
    const bool on_screen =
        first_particles && bodies_known && (!session.mesh_visible() || uploaded_mesh != 0);
    if (o.frames > 0 && (on_screen || waited_out)) ++frames_counted;
    if (o.frames > 0 && frames_counted >= o.frames) {
      if (!o.screenshot.empty()) write_screenshot(o.screenshot, w, h);
      quit = true;
    }
    SDL_GL_SwapWindow(window.get());
    if (first_particles) {
      ++frames_with_particles;
      work_seconds += std::chrono::duration<double>(Clock::now() - now).count();
    }

    if (o.max_fps > 0) {
      const auto budget = std::chrono::duration<double>(1.0 / o.max_fps);
      const auto spent = Clock::now() - now;
      if (spent < budget) std::this_thread::sleep_for(budget - spent);
    }
  }

  const double total = std::chrono::duration<double>(Clock::now() - started).count();
  if (o.frames > 0) {
    std::printf("rendered %d frames in %.2f s, %u particles, connection %s\n", frames_rendered,
                total, renderer.particle_count(), std::string(to_string(connection)).c_str());
    if (frames_with_particles > 0)
      std::printf(
          "with particles: %d frames, %.2f ms of work each (%.0f fps uncapped), "
          "%d uploads of %.2f ms each\n",
          frames_with_particles, 1e3 * work_seconds / frames_with_particles,
          frames_with_particles / work_seconds, uploads,
          uploads ? 1e3 * upload_seconds / uploads : 0.0);
    if (!o.screenshot.empty()) std::printf("wrote %s\n", o.screenshot.c_str());
  }
  if (o.pass_times && !pass_times.empty()) {
    std::printf("pass times in the %s mode at %dx%d, %u particles (ms: min / median / max):\n",
                std::string(to_string(toggles.mode)).c_str(), o.width, o.height,
                renderer.particle_count());
    // The machine's load at the end of the run, since other work skews the figures.
    if (std::FILE* f = std::fopen("/proc/loadavg", "r")) {
      char line[128] = {};
      if (std::fgets(line, sizeof line, f)) std::printf("  load average: %s", line);
      std::fclose(f);
    }
    for (const auto& p : pass_times.summary())
      std::printf("  %-10s %8.2f %8.2f %8.2f  (%zu frames)\n", p.pass.c_str(), p.min_ms,
                  p.median_ms, p.max_ms, p.frames);
  }
  if (o.frames > 0) {
    if (!first_particles) {
      std::fprintf(stderr, "sph-viewer: no particle frame arrived from %s within %.0f s\n",
                   net.pub_endpoint.c_str(), o.wait_seconds);
      return 2;
    }
    if (session.mesh_visible() && uploaded_mesh == 0) {
      std::fprintf(stderr, "sph-viewer: no mesh frame arrived from %s within %.0f s\n",
                   net.pub_endpoint.c_str(), o.wait_seconds);
      return 2;
    }
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  Options o;
  CLI::App app{
      "sph-viewer: draws an sph-server's fluid and steers it.\n"
      "Keys: arrows and q/e move the camera, mouse drag orbits (on a kinematic or dynamic body:\n"
      "drags it through the water, for every viewer to see), wheel zooms, Tab cycles the\n"
      "drawing mode (particles -> surface -> mesh), F6 full screen, Space or P pause/resume,\n"
      "Esc quits. Modes: particles (shaded spheres), surface (a smooth water surface made on\n"
      "the GPU from the particles; needs float render targets) and mesh (the server's\n"
      "marching-cubes mesh; the server builds it only while a viewer shows it)."};
  auto* server = app.add_option("--server", o.server,
                                "host of an sph-server on the default ports (5570 publish, "
                                "5571 commands)")
                     ->check(
                         [](const std::string& host) {
                           // A full endpoint belongs in --pub/--cmd, not here.
                           const bool plain =
                               !host.empty() && host.find_first_of(":/ ") == std::string::npos;
                           return plain ? std::string()
                                        : "a host name or address without scheme or port "
                                          "(use --pub and --cmd for full endpoints)";
                         },
                         "HOST");
  auto* pub =
      app.add_option("--pub", o.pub, "publish endpoint of the server")->capture_default_str();
  auto* cmd =
      app.add_option("--cmd", o.cmd, "command endpoint of the server")->capture_default_str();
  server->excludes(pub)->excludes(cmd);
  app.add_flag("--fullscreen", o.fullscreen, "start in full screen (F6 toggles)");
  app.add_option("--width", o.width, "window width, pixels")
      ->check(CLI::Range(64, 16384))
      ->capture_default_str();
  app.add_option("--height", o.height, "window height, pixels")
      ->check(CLI::Range(64, 16384))
      ->capture_default_str();
  auto* frames =
      app.add_option("--frames", o.frames, "render N frames once particles arrive, then exit")
          ->check(CLI::PositiveNumber);
  app.add_option("--screenshot", o.screenshot, "write the last of the --frames as a PNG file")
      ->needs(frames)
      ->check(
          [](const std::string& path) {
            const bool png = path.size() > 4 && (path.ends_with(".png") || path.ends_with(".PNG"));
            return png ? std::string() : "the file name must end in .png";
          },
          "FILE.png");
  app.add_option("--wait", o.wait_seconds,
                 "with --frames: seconds to wait for the first particle frame before counting "
                 "frames anyway (exit code 2 if none came)")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  app.add_flag("--hide-ui", o.hide_ui, "draw no HUD and panel (clean pictures for tests)");
  auto* draw = app.add_option("--draw", o.draw, "drawing mode at start: particles, surface or mesh")
                   ->check(CLI::IsMember({"particles", "surface", "mesh"}))
                   ->capture_default_str();
  auto* surface =
      app.add_flag("--surface", o.surface, "start in the surface mode (same as --draw surface)")
          ->excludes(draw);
  app.add_flag("--mesh", o.mesh, "start in the mesh mode (same as --draw mesh)")
      ->excludes(draw)
      ->excludes(surface);
  app.add_flag("--pass-times", o.pass_times,
               "time each drawing pass (glFinish after each) and print min/median/max at exit");
  app.add_flag("--no-float-targets", o.no_float_targets,
               "behave as on a GPU that cannot render into float textures (no surface mode)");
  app.add_flag("--colour-by-speed", o.colour_by_speed, "colour particles by speed");
  app.add_flag("--no-particles", o.no_particles,
               "start with the particles hidden (with --mesh: the mesh alone)");
  app.add_option("--encoding", o.encoding,
                 "particle frames: compact (positions within 1/128 of the particle spacing, "
                 "zstd; for slow links) or float32 (exact)")
      ->check(CLI::IsMember({"compact", "float32"}))
      ->capture_default_str();
  app.add_option("--every", o.every, "compact frames: take every Nth published frame (1, 2, 4, 8)")
      ->check(CLI::IsMember({1, 2, 4, 8}))
      ->capture_default_str();
  app.add_flag("--fixed-rate", o.fixed_rate,
               "keep --encoding and --every even when frames are missed (otherwise the viewer "
               "halves its rate while the link drops frames and raises it after a quiet spell, "
               "and float32 frames that are missed give way to compact ones)");
  app.add_option("--max-fps", o.max_fps, "frame rate cap, 0 for none")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  app.add_option("--yaw", o.pose.yaw_deg, "camera yaw about +y, degrees")->capture_default_str();
  app.add_option("--pitch", o.pose.pitch_deg, "camera pitch, degrees (positive looks down)")
      ->check(CLI::Range(-89.0, 89.0))
      ->capture_default_str();
  app.add_option("--distance", o.pose.distance, "camera distance from the cube's centre, m")
      ->check(CLI::Range(0.05, 50.0))
      ->capture_default_str();
  sph::net::add_client_security_options(app, o.security);
  CLI11_PARSE(app, argc, argv);
  try {
    return run(o);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "sph-viewer: %s\n", e.what());
    return 1;
  }
}
