// Error measures of the validation cases, as pure functions of particle data and time series, so
// that each can be unit-tested on synthetic input without running the solver.
#pragma once

#include <Eigen/Core>
#include <functional>
#include <span>
#include <string>
#include <vector>

namespace sph::report {

// A hydrostatic column: the fluid rests on the floor y = floor_y and fills it to the height H.
struct HydrostaticSetup {
  double floor_y = 0;       // m
  double height = 0;        // H, m
  double rest_density = 0;  // rho0, kg/m^3
  double gravity = 0;       // g, m/s^2
  double stiffness = 0;     // k in p = k (rho - rho0), m^2/s^2
  double support = 0;  // h, m: bins closer than h to the floor or surface are "near a boundary"
  int bins = 10;       // depth bins over [floor, floor + H]
};

// Accumulates pressure and density per depth bin over several snapshots (averaging out the
// sound waves that remain after settling).
class HydrostaticProfile {
 public:
  explicit HydrostaticProfile(const HydrostaticSetup& setup);
  void add(std::span<const Eigen::Vector3f> position, std::span<const float> pressure,
           std::span<const float> density);

  struct Result {
    // RMS over the depth bins of (p_measured - rho0 g (H - y)), relative to rho0 g H.
    double pressure_rms = 0;
    // The same over the bins at least h away from the floor and the surface.
    double pressure_rms_interior = 0;
    // (rho - rho0)/rho0 at the floor, from a straight-line fit of the interior bins (the wall
    // bins lack half their kernel support), and what hydrostatics predicts: g H / k.
    double bottom_compression = 0;
    double bottom_compression_expected = 0;
    // The least-squares factor s in p_measured ~ s rho0 g (H - y), and the RMS left after it
    // (relative to rho0 g H): a solver whose pressure gradient is off by a constant factor has a
    // hydrostatic shape with s != 1.
    double pressure_scale = 0;
    double pressure_shape_rms = 0;
    int empty_bins = 0;                // bins without a particle (left out of every sum)
    std::vector<double> bin_centre;    // m above the floor
    std::vector<double> bin_pressure;  // Pa, mean
    std::vector<double> bin_expected;  // Pa
    std::vector<double> bin_density;   // kg/m^3, mean
  };
  // Throws std::runtime_error when fewer than three bins, or fewer than two interior bins,
  // received a particle (the column is not where the setup says it is).
  Result result() const;

 private:
  HydrostaticSetup setup_;
  std::vector<double> sum_p_, sum_rho_;
  std::vector<long> count_;
};

// The largest x - back_x of a particle in the band floor_y <= y < floor_y + band that has at least
// `support_count` other band particles within `gap` behind it (in x): spray particles that flew
// ahead on their own do not count. Returns 0 when the band is empty.
double front_position(std::span<const Eigen::Vector3f> position, double back_x, double floor_y,
                      double band, double gap, int support_count = 2);

// The same measured upwards: the largest y - floor_y of a particle within `band` of the back wall
// (back_x <= x < back_x + band) with support below it.
double height_at_wall(std::span<const Eigen::Vector3f> position, double back_x, double floor_y,
                      double band, double gap, int support_count = 2);

// Linear interpolation of (t, y) at t_query; t must be increasing. Outside the range the end value.
double interpolate(std::span<const double> t, std::span<const double> y, double t_query);

// RMS over the reference points of (run(T_ref) - Z_ref), the run interpolated at each T_ref.
// Throws std::runtime_error when the run does not cover the reference's T range.
double rms_against_reference(std::span<const double> run_t, std::span<const double> run_z,
                             std::span<const double> ref_t, std::span<const double> ref_z);

// The time shift of the run that fits the reference best: the dT minimising the RMS over the
// reference points of (run(T_ref - dT) - Z_ref). dT > 0: the run leads the data (reaches each Z
// dT earlier). Before the run's first sample the run is taken at its first value (the column at
// rest before its release); the run must cover the reference shifted by up to max_shift.
// Searched on a grid of max_shift / 1000 over [-max_shift, max_shift], then refined by golden
// section within one grid step. Throws std::runtime_error when the run ends before
// ref_t.back() + max_shift.
struct TimeShiftFit {
  double shift = 0;  // dT
  double rms = 0;    // the RMS at dT
};
TimeShiftFit best_time_shift(std::span<const double> run_t, std::span<const double> run_z,
                             std::span<const double> ref_t, std::span<const double> ref_z,
                             double max_shift = 1.0);

// The least-squares slope dy/dt of the samples with t in [t_lo, t_hi]. Throws
// std::runtime_error when fewer than two distinct t lie in that range.
double fitted_slope(std::span<const double> t, std::span<const double> y, double t_lo, double t_hi);

struct Reference {
  std::vector<double> t, z;
};
// Reads a "T,Z" CSV (lines starting with '#' are comments, the first other line is the header).
// Throws std::runtime_error naming the file and the line on bad input.
Reference read_reference_csv(const std::string& path);

// Angular frequency of the dominant oscillation of s(t): the omega in [omega_min, omega_max] whose
// least-squares fit s ~ c0 + c1 t + A cos(omega t) + B sin(omega t) leaves the least residual.
struct OscillationFit {
  double omega = 0;      // rad/s
  double amplitude = 0;  // sqrt(A^2 + B^2)
  double r_squared = 0;  // fraction of the (detrended) variance the fit explains
};
OscillationFit fit_oscillation(std::span<const double> t, std::span<const double> s,
                               double omega_min, double omega_max);

// The l = 2 shape measure of a particle cloud about its centre of mass:
// sum (2 z^2 - x^2 - y^2) / sum (x^2 + y^2 + z^2); zero for a sphere and for a cubic lattice.
double quadrupole_deformation(std::span<const Eigen::Vector3f> position);

// A tank's free surface beside a floating body, from the particles (box centred at the origin,
// edges box_size, initial spacing d): over the columns of the floor's d lattice whose centre
// lies at least keep_out from the tank's vertical centre line (max(|x|, |z|) >= keep_out), the
// mean of the top particle's height, plus d/2 (its own extent). NaN when no column qualifies.
// tools/report/floating_box.cpp; tests/sim/bodies_dynamic_test.cpp.
double surface_level(std::span<const Eigen::Vector3f> position, const Eigen::Vector3f& box_size,
                     float d, float keep_out);

// The hydrostatic pressure at a tank's walls: the least-squares line p = slope (zero - y) through
// the particles of surface_level's columns (max(|x|, |z|) >= keep_out on the floor's d lattice)
// between 2 d above the floor and `top`. `points` counts them; slope and zero are 0 with fewer
// than two distinct heights.
struct HydrostaticFit {
  double slope = 0;  // -dp/dy, Pa/m
  double zero = 0;   // the height where the line reaches p = 0, m
  long points = 0;
};
HydrostaticFit wall_pressure_fit(std::span<const Eigen::Vector3f> position,
                                 std::span<const float> pressure, const Eigen::Vector3f& box_size,
                                 float d, float keep_out, double top);

// The still level L that the water's mass gives in that tank with a body whose volume under a
// plane s above its lowest point `low` is submerged(s): A (L - floor) = M / rho0 + submerged(L -
// low), by fixed-point steps (the body's part is small beside A times the depth). M / rho0 is the
// water's volume at its rest density, the level Archimedes' draft is measured from; the fluid's
// compression is left out (both solvers hold their deep density within 0.2% of rho0). Not
// N d^3: a particle's mass is calibrated to its kernel's sum over the seeding lattice
// (fluid_fill.h), and once the lattice has relaxed it holds m / rho0, which is 0.94 d^3 for
// Müller's kernels (docs/design.md, "Solid bodies", "The floating draft").
// tools/report/floating_box.cpp; tests/sim/bodies_dynamic_test.cpp.
double mass_level(double fluid_mass, double rest_density, const Eigen::Vector3f& box_size,
                  double low, const std::function<double(double)>& submerged);

}  // namespace sph::report
