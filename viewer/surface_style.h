// What the panel edits about the screen-space water surface (surface_renderer.h), and how it
// turns into world and pixel sizes. Lengths are held in particle spacings, so the defaults follow
// the spacing each frame carries (twice ParticleFrame.particle_radius) and a scene with finer
// particles looks the same. Window-free, so tests can check the mapping.
#pragma once

#include <array>

namespace sph::viewer {

struct SurfaceStyle {
  // Radius of the spheres splatted into the depth and thickness passes, in particle radii. A
  // little over one closes the gaps between neighbours on a lattice.
  float sphere_scale = 1.25f;
  // Spatial standard deviation of the depth smoothing filter, in particle spacings, and how many
  // times the (horizontal then vertical) filter runs.
  float smoothing_radius = 1.5f;
  int smoothing_iterations = 3;
  // Depth differences beyond about this many spacings are not averaged together (the filter's
  // range term), so the front of the fluid does not melt into a part behind it.
  float depth_range = 1.0f;
  // Colour the water scatters back where it is deep, linear RGB in 0..1.
  std::array<float, 3> colour = {0.05f, 0.28f, 0.62f};
  // Optical depth per particle spacing of water: the picture behind fades by Beer-Lambert's law,
  // each channel by how little of it the colour has (red goes first, as in real water), and the
  // water's colour takes its place at the same rate.
  float absorption = 0.4f;
  // How far the background seen through the water shifts along the surface normal, as a length in
  // the picture plane per length of water passed through.
  float refraction = 0.25f;
};

// A style in world units for a frame of a given particle radius (m).
struct SurfaceWorldStyle {
  float sphere_radius = 0;    // m
  float smoothing_sigma = 0;  // m
  int iterations = 0;
  float depth_sigma = 0;  // m
  std::array<float, 3> colour{};
  std::array<float, 3> absorption_per_m{};  // 1/m per channel (Beer-Lambert)
  float scattering_per_m = 0;  // 1/m, the rate at which the water's colour replaces the picture
  float refraction = 0;        // background shift (m, in the picture plane) per m of thickness
  float spacing = 0;           // m
};

SurfaceWorldStyle to_world(const SurfaceStyle& style, float particle_radius_m);

}  // namespace sph::viewer
