// The viewer's three ways of drawing the fluid, in the order Tab cycles through them: the
// particles as shaded sphere sprites, a smooth water surface built in screen space from the same
// particles (surface_renderer.h), and the server's marching-cubes mesh. Only the mesh mode needs
// the server's mesh topic. Window-free, so the session and the tests share it.
#pragma once

#include <array>
#include <optional>
#include <string>
#include <string_view>

namespace sph::viewer {

enum class DrawMode { particles, surface, mesh };

inline constexpr std::array<DrawMode, 3> kDrawModes = {DrawMode::particles, DrawMode::surface,
                                                       DrawMode::mesh};

std::string_view to_string(DrawMode mode);
std::optional<DrawMode> parse_draw_mode(std::string_view name);

// Which modes this GPU can draw (the particle and mesh modes need nothing beyond GL 3.3 core).
struct DrawModeSupport {
  bool surface = true;
  bool can_draw(DrawMode mode) const { return mode != DrawMode::surface || surface; }
  // "particles, surface, mesh": the modes that can be drawn, in cycling order.
  std::string list() const;
};

// The mode after `mode` in the cycle particles -> surface -> mesh -> particles, skipping what
// cannot be drawn.
DrawMode next_draw_mode(DrawMode mode, const DrawModeSupport& support);

}  // namespace sph::viewer
