// The surface force's weight for the missing gas side.
//
// In a fluid with a gas phase, grad c runs through the whole interface and integrates to 1 across
// it, so f = sigma kappa grad c is sigma kappa per unit area. With the fluid alone, only the
// fluid's half of the interface carries particles, and how much of the delta function they
// sample depends on how the outer particles sit (a flat lattice face samples 0.52 of it, the
// rounded lattice of a ball about 0.3). So the weight is measured the way the physics states it:
// a lattice ball at rest, of radius 4 h, must carry the Young-Laplace pressure jump 2 sigma / R,
// i.e. its inward surface force summed over the ball is 2 sigma / R times its area.
// The oscillation frequency of a drop (sph-report's droplet) is then an independent check.
#pragma once

#include "kernels.h"
#include "parameters.h"

namespace sph {

// w for the given kernels, lattice spacing d and particle mass; params give rho0, the threshold
// and the support ratio (h = support_ratio d). Runs the real density and surface stages on the
// ball (a few thousand particles), once per rebuild.
float calibrate_surface_weight(const Kernels& kernels, float spacing, float mass,
                               const Parameters& params);

}  // namespace sph
