// Colours the renderer uses that tests look for in screenshots: the edges are drawn in exactly
// this colour (no lighting, no blending), the background is cleared to this one. RGBA, 0..1.
#pragma once

namespace sph::viewer {

inline constexpr float kEdgeColour[4] = {0.92f, 0.92f, 0.85f, 1.0f};
inline constexpr float kBackgroundColour[4] = {0.07f, 0.08f, 0.10f, 1.0f};
// Solid bodies by kind, before lighting (warm, so that no shade of them passes for water blue),
// and the one being dragged.
inline constexpr float kStaticBodyColour[3] = {0.72f, 0.60f, 0.46f};
inline constexpr float kKinematicBodyColour[3] = {0.95f, 0.55f, 0.20f};
inline constexpr float kDynamicBodyColour[3] = {0.45f, 0.80f, 0.35f};
inline constexpr float kDraggedBodyColour[3] = {1.00f, 0.85f, 0.30f};

}  // namespace sph::viewer
