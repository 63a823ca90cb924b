// Writing what was drawn to a PNG (stb_image_write), for tests and the README's picture.
#pragma once

#include <string>

namespace sph::viewer {

// Reads the back buffer of the current GL context (call after drawing, before the swap) and
// writes it as an RGB PNG, top row first. Throws std::runtime_error naming the file on failure.
void write_screenshot(const std::string& path, int width, int height);

}  // namespace sph::viewer
