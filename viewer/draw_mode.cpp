#include "draw_mode.h"

namespace sph::viewer {

std::string_view to_string(DrawMode mode) {
  switch (mode) {
    case DrawMode::particles:
      return "particles";
    case DrawMode::surface:
      return "surface";
    case DrawMode::mesh:
      return "mesh";
  }
  return "particles";
}

std::optional<DrawMode> parse_draw_mode(std::string_view name) {
  for (DrawMode m : kDrawModes)
    if (to_string(m) == name) return m;
  return std::nullopt;
}

std::string DrawModeSupport::list() const {
  std::string out;
  for (DrawMode m : kDrawModes) {
    if (!can_draw(m)) continue;
    if (!out.empty()) out += ", ";
    out += to_string(m);
  }
  return out;
}

DrawMode next_draw_mode(DrawMode mode, const DrawModeSupport& support) {
  std::size_t i = 0;
  while (kDrawModes[i] != mode) ++i;
  for (std::size_t k = 1; k <= kDrawModes.size(); ++k) {
    const DrawMode m = kDrawModes[(i + k) % kDrawModes.size()];
    if (support.can_draw(m)) return m;
  }
  return mode;
}

}  // namespace sph::viewer
