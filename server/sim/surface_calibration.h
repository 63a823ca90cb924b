// The surface force's two constants for the current support ratio (surface_tension_stage.cpp).
//
// - layer_length_h: |n| h in the outermost layer of a flat lattice face. The surface layer is
//   picked relative to it (|n| h between 0.3 and 0.8 of it), so the same layer is picked at every
//   support ratio: 1.00 at ratio 2, 1.12 at 3, but 0.32 at 1.2.
// - weight: makes up for the missing gas side. In a fluid with a gas phase, grad c runs through
//   the whole interface and integrates to 1 across it, so f = sigma kappa grad c is sigma kappa per
//   unit area. With the fluid alone, only the fluid's half of the interface carries particles, and
//   how much of the delta function they sample depends on how the outer particles sit (a weight
//   taken from a flat face gave a ball 1.66-1.77 times the pressure it should carry; the measured
//   weights are 1.46-1.89 over the support ratios allowed). So it is
//   measured the way the physics states it: a lattice ball at rest, of radius 4 h, must carry the
//   Young-Laplace pressure jump 2 sigma / R, i.e. its inward surface force summed over the ball is
//   2 sigma / R times its area. The oscillation frequency of a drop (sph-report's droplet) and the
//   pressure of a relaxed drop of another size (tests/sim) are then independent checks.
// Both depend on the support ratio only (h, d, m and rho0 scale out), so they are computed once
// per ratio and kept.
#pragma once

namespace sph {

struct SurfaceCalibration {
  float layer_length_h = 1;
  float weight = 1;
};

// Runs the real density and surface stages on the ball (2k particles at support ratio 2, 7k at 3,
// 17k at 4) the first time a ratio is asked for; thread-safe. Throws std::runtime_error if the
// ball's surface force does not point inwards (it always does for ratios in [1.2, 4]).
SurfaceCalibration surface_calibration(double support_ratio);

}  // namespace sph
