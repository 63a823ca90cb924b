// Particle data as a structure of arrays: one contiguous array per attribute, all of the same
// length, and one place (reorder) that permutes every array together.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <span>
#include <vector>

namespace sph {

struct Particles {
  // Vector3f is 12 bytes with no padding, so positions.data() is a packed x y z float32 array
  // (what the wire and the viewer's GL buffer take as they are).
  std::vector<Eigen::Vector3f> position;  // m, world frame
  std::vector<Eigen::Vector3f> velocity;  // m/s
  std::vector<Eigen::Vector3f> accel;     // m/s^2, last computed
  std::vector<float> density;             // kg/m^3
  std::vector<float> pressure;            // Pa
  // DFSPH's stiffness kappa_i/rho_i from the particle's last constant-density and divergence-free
  // solves, m^5/(kg s^2) and m^5/(kg s): the warm starts of the next (dfsph_solver.h).
  std::vector<float> dfsph_density_kappa;
  std::vector<float> dfsph_divergence_kappa;

  std::size_t size() const { return position.size(); }
  void resize(std::size_t n);
  void clear() { resize(0); }
  // Which arrays a reorder carries: all of them, or only those the next sub-step reads before it
  // recomputes them (the density pass rewrites density and pressure of every particle first;
  // DFSPH's stiffness is its warm start, and Müller's solver neither reads nor keeps it: a switch
  // of solver zeroes it, Simulation::set_parameters).
  enum class Carry { all, motion, motion_and_dfsph };
  // Applies the permutation new[i] = old[order[i]] to the arrays that carry says (the others are
  // left as they were, in the old order). With scratch, the new arrays are built in scratch's
  // storage and the old ones are left there for the next call, so that a reorder every sub-step
  // allocates (and page-faults) nothing once scratch has grown.
  void reorder(std::span<const std::uint32_t> order, Particles* scratch = nullptr,
               Carry carry = Carry::all);
  const float* position_data() const { return position.empty() ? nullptr : position[0].data(); }
};

}  // namespace sph
