#include "screenshot.h"

#include <GL/glcorearb.h>
#include <stb_image_write.h>

#include <cstdint>
#include <cstring>
#include <stdexcept>
#include <vector>

namespace sph::viewer {

void write_screenshot(const std::string& path, int width, int height) {
  if (width <= 0 || height <= 0)
    throw std::runtime_error("cannot write " + path + ": the window has no pixels");
  const std::size_t row = static_cast<std::size_t>(width) * 3;
  std::vector<std::uint8_t> pixels(row * static_cast<std::size_t>(height));
  while (glGetError() != GL_NO_ERROR) {
    // Errors of earlier calls are not the read-back's.
  }
  glReadBuffer(GL_BACK);
  glPixelStorei(GL_PACK_ALIGNMENT, 1);
  glReadPixels(0, 0, width, height, GL_RGB, GL_UNSIGNED_BYTE, pixels.data());
  if (const GLenum err = glGetError(); err != GL_NO_ERROR)
    throw std::runtime_error("cannot write " + path + ": glReadPixels failed with GL error " +
                             std::to_string(err));
  // GL's rows start at the bottom, PNG's at the top.
  std::vector<std::uint8_t> line(row);
  for (int y = 0; y < height / 2; ++y) {
    std::uint8_t* a = pixels.data() + static_cast<std::size_t>(y) * row;
    std::uint8_t* b = pixels.data() + static_cast<std::size_t>(height - 1 - y) * row;
    std::memcpy(line.data(), a, row);
    std::memcpy(a, b, row);
    std::memcpy(b, line.data(), row);
  }
  if (!stbi_write_png(path.c_str(), width, height, 3, pixels.data(), static_cast<int>(row)))
    throw std::runtime_error("cannot write " + path +
                             " (does the folder exist and is it writable?)");
}

}  // namespace sph::viewer
