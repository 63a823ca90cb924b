#include "surface_style.h"

#include <algorithm>
#include <cmath>

namespace sph::viewer {

SurfaceWorldStyle to_world(const SurfaceStyle& s, float particle_radius_m) {
  // A frame without a radius (an empty scene) still gets finite, positive sizes.
  const float radius =
      std::isfinite(particle_radius_m) && particle_radius_m > 0 ? particle_radius_m : 0.01f;
  const float spacing = 2 * radius;
  SurfaceWorldStyle w;
  w.spacing = spacing;
  w.sphere_radius = std::max(s.sphere_scale, 0.1f) * radius;
  w.smoothing_sigma = std::max(s.smoothing_radius, 0.0f) * spacing;
  w.iterations = std::clamp(s.smoothing_iterations, 0, 32);
  w.depth_sigma = std::max(s.depth_range, 0.01f) * spacing;
  for (int c = 0; c < 3; ++c) {
    w.colour[c] = std::clamp(s.colour[c], 0.0f, 1.0f);
    // Channels the water's colour lacks are absorbed most; none is absorbed not at all.
    const float share = 1.1f - w.colour[c];
    w.absorption_per_m[c] = std::max(s.absorption, 0.0f) * share / spacing;
  }
  w.scattering_per_m = std::max(s.absorption, 0.0f) / spacing;
  w.refraction = std::max(s.refraction, 0.0f);
  return w;
}

}  // namespace sph::viewer
