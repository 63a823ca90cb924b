// The window: SDL2 with an OpenGL 3.3 core context and Dear ImGui's SDL2 + OpenGL3 backends,
// created in that order and released in reverse. Works with a display, under Xvfb, and with
// SDL_VIDEODRIVER=offscreen (EGL, no X server).
#pragma once

#include <SDL.h>

namespace sph::viewer {

struct WindowSettings {
  int width = 1280;  // pixels
  int height = 800;
  bool fullscreen = false;
};

class Window {
 public:
  // Throws std::runtime_error with SDL's reason when there is no display or no GL 3.3.
  explicit Window(const WindowSettings& settings);
  ~Window();
  Window(const Window&) = delete;
  Window& operator=(const Window&) = delete;

  SDL_Window* get() const { return window_; }
  // The GL framebuffer's size (larger than the window on high-DPI screens).
  void drawable_size(int& width, int& height) const;
  void toggle_fullscreen();

 private:
  [[noreturn]] void fail(const char* what);

  SDL_Window* window_ = nullptr;
  SDL_GLContext context_ = nullptr;
};

}  // namespace sph::viewer
