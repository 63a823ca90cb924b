// The validation cases: each builds its scene in code, runs it with one resolution and one
// time-step policy, and measures its error against a known answer (hydrostatics, Martin & Moyce's
// dam-break front, the l = 2 droplet frequency).
#pragma once

#include <iosfwd>
#include <string>
#include <utility>
#include <vector>

#include "measures.h"
#include "run_monitor.h"

namespace sph::report {

// adaptive: time_step is the output interval and the library's stability limits pick the
// sub-steps. fixed: adaptive_time_step = 0 and the step is the CFL prediction 0.25 h / sqrt(k)
// (the original program's way, with its step chosen well).
enum class DtPolicy { adaptive, fixed };
std::string to_string(DtPolicy policy);

// Moves every coordinate of every particle's initial position by up to 4 float ulps (random from
// `seed`; 0: not at all). The runs are deterministic; a few seeds show how far round-off
// (a compiler, another summation order) moves a case's figures (tools/report/thresholds.cpp).
void perturb_positions(Simulation& sim, unsigned seed);

// Sets params for the policy: fixed takes sph::fixed_time_step (adaptive off) and returns that
// step; adaptive takes adaptive_step as the output interval and returns 0.
double apply_dt_policy(DtPolicy policy, double h, double adaptive_step, Parameters& params);

struct CaseResult {
  std::string case_name;  // still_water, dam_break, droplet
  int requested_particles = 0;
  int particles = 0;  // as seeded by the library
  DtPolicy policy = DtPolicy::adaptive;
  double fixed_dt = 0;     // s, the fixed policy's step (0 for adaptive)
  std::string error_name;  // what `error` measures
  double error = 0;
  std::vector<std::pair<std::string, double>> measures;  // every other measured value, named
  Health health;
  bool ok = true;    // false when the run failed (exception, non-finite, ...)
  std::string note;  // why it failed, or remarks
  double measure(const std::string& name) const;  // NaN when absent
};

struct StillWaterConfig {
  int particles = 2000;
  unsigned perturb_seed = 0;  // perturb_positions after seeding
  DtPolicy policy = DtPolicy::adaptive;
  double width = 0.1;         // column width and depth, m (the column fills the box's floor)
  double height = 0.2;        // H, m
  double settle_time = 0.5;   // s before the profile is measured
  double measure_time = 0.1;  // s over which it is averaged
};
CaseResult run_still_water(const StillWaterConfig& config, std::ostream& progress);

struct DamBreakConfig {
  int particles = 4000;
  unsigned perturb_seed = 0;  // perturb_positions after seeding
  DtPolicy policy = DtPolicy::adaptive;
  double a = 0.05715;         // column width, m (Martin & Moyce's 2.25 in)
  double tank_length = 10.0;  // in units of a
  double tank_height = 4.0;   // in units of a
  double depth = 1.0;         // in units of a: a full 3-D column a deep, walls front and back
  double stiffness = 1000.0;  // k, m^2/s^2 (the table's default)
  double viscosity = 1e-3;    // mu, Pa s (water)
  double solver = 0;          // the parameter `solver`: 0 mueller2003, 1 dfsph
  double wall_slip = Parameters{}.wall_slip;  // the walls' tangential slip, 1 free .. 0 no slip
  double end_T = 8.0;         // run until T = t sqrt(2 g / a) reaches this
  double output_dT = 0.02;    // T between samples of the series
  std::string reference_csv;  // Martin & Moyce's T,Z
  std::string series_csv;     // where to write T,Z,H ("" for nowhere)
};
struct DamBreakSeries {
  std::vector<double> T, Z, H;
};
CaseResult run_dam_break(const DamBreakConfig& config, std::ostream& progress,
                         DamBreakSeries* series_out = nullptr);

struct DropletConfig {
  int particles = 2000;
  unsigned perturb_seed = 0;  // perturb_positions after seeding
  DtPolicy policy = DtPolicy::adaptive;
  double radius = 0.01;             // R, m
  double surface_tension = 0.0728;  // sigma, N/m (water)
  double viscosity = 1e-3;          // mu, Pa s: damping rate 5 nu / R^2 is far below omega
  double stiffness = 10.0;          // k: c = 3.2 m/s, far above the oscillation's speeds
  // h / spacing. The curvature of a drop only a few h across needs more neighbours than the
  // solver's default 2: at 2 the surface force's noise heats the drop (kinetic energy 30-110 times
  // the mode's at 2000 particles), at 3 it stays within a few times.
  double support_ratio = 3.0;
  double amplitude = 0.1;        // initial l = 2 deformation rate, as a fraction of R per 1/omega
  double periods = 3.0;          // simulated time in periods of the theoretical frequency
  double relax_periods = 1.5;    // at rest with relax_viscosity first (see droplet.cpp)
  double relax_viscosity = 0.1;  // Pa s
  std::string series_csv;        // where to write t/T, q, kinetic energy / mode's ("" for nowhere)
};
CaseResult run_droplet(const DropletConfig& config, std::ostream& progress);

// omega^2 = 8 sigma / (rho R^3): the l = 2 mode of an inviscid drop (Rayleigh 1879, Lamb 1932).
double droplet_omega(double sigma, double rho, double radius);

}  // namespace sph::report
