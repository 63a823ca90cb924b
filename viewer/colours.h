// Colours the renderer uses that tests look for in screenshots: the edges are drawn in exactly
// this colour (no lighting, no blending), the background is cleared to this one. RGBA, 0..1.
#pragma once

namespace sph::viewer {

inline constexpr float kEdgeColour[4] = {0.92f, 0.92f, 0.85f, 1.0f};
inline constexpr float kBackgroundColour[4] = {0.07f, 0.08f, 0.10f, 1.0f};

}  // namespace sph::viewer
