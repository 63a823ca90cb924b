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

// adaptive: time_step is the output interval and the solver picks the sub-steps within it
// (Müller's solver: the stability limits, docs/design.md; DFSPH: its CFL step on the largest
// speed, 0.4 d / v_max). fixed: adaptive_time_step = 0 and one constant step predicted before the
// run. Müller's solver: the sound speed's CFL step 0.25 h / sqrt(k) (the original program's way,
// with its step chosen well). DFSPH: its own CFL step 0.4 d / v at the case's speed scale v known
// in advance (the dam break's Ritter front speed, the still column's long-wave speed, the
// droplet's mode speed), within the explicit terms' limits at rest and sqrt(0.8 d / g).
enum class DtPolicy { adaptive, fixed };
std::string to_string(DtPolicy policy);

// The solver names of the parameter `solver` ("mueller2003", "dfsph"), by its value.
std::string solver_name(double solver);

// Moves every coordinate of every particle's initial position by up to 4 float ulps (random from
// `seed`; 0: not at all). The runs are deterministic; a few seeds show how far round-off
// (a compiler, another summation order) moves a case's figures (tools/report/thresholds.cpp).
void perturb_positions(Simulation& sim, unsigned seed);

// What the fixed policy's step is predicted from: h, the spacing d, and the case's speed scale
// (m/s; used by DFSPH only).
struct DtScales {
  double h = 0, spacing = 0, speed = 0;
};
// Sets params for the policy (params.solver already chosen): fixed takes the solver's constant
// step (adaptive off, see DtPolicy) and returns it; adaptive takes adaptive_step as the output
// interval and returns 0.
double apply_dt_policy(DtPolicy policy, const DtScales& scales, double adaptive_step,
                       Parameters& params);

struct CaseResult {
  std::string case_name;  // still_water, dam_break, droplet, floating_box, submerged_*
  int requested_particles = 0;
  int particles = 0;                   // as seeded by the library
  std::string solver = "mueller2003";  // the parameter `solver` the run used, by name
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

// Takes the run's health into out; when the run went non-finite or took no sample after
// settling, marks the case failed (error NaN, the reason in note) and returns false.
bool take_health(CaseResult& out, const Health& health, long samples);
// A case with a body: marks it failed when fluid was inside the body after a step (fluid_inside,
// summed over the steps) or particles left the box.
void flag_body_failures(CaseResult& out, int fluid_inside);

struct StillWaterConfig {
  int particles = 2000;
  unsigned perturb_seed = 0;  // perturb_positions after seeding
  DtPolicy policy = DtPolicy::adaptive;
  double solver = 0;                          // the parameter `solver`: 0 mueller2003, 1 dfsph
  double wall_slip = Parameters{}.wall_slip;  // the walls' tangential slip, 1 free .. 0 no slip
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
  double end_T = 8.0;                         // run until T = t sqrt(2 g / a) reaches this
  double output_dT = 0.02;                    // T between samples of the series
  std::string reference_csv;                  // Martin & Moyce's T,Z
  std::string series_csv;                     // where to write T,Z,H ("" for nowhere)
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
  double solver = 0;                // the parameter `solver`: 0 mueller2003, 1 dfsph
  double radius = 0.01;             // R, m
  double surface_tension = 0.0728;  // sigma, N/m (water)
  double viscosity = 1e-3;          // mu, Pa s: damping rate 5 nu / R^2 is far below omega
  double stiffness = 10.0;          // k: c = 3.2 m/s, far above the oscillation's speeds
  // h / spacing. The curvature of a drop only a few h across needs more neighbours than the
  // solver's default 2: at 2 the surface force's noise heats the drop (kinetic energy 30-110 times
  // the mode's at 2000 particles), at 3 it stays within a few times.
  double support_ratio = 3.0;
  // DFSPH's: its cubic spline at h = 2 d, the papers' support (README, "A second pressure
  // solver"). At 3 its density solve diverged on the relaxing 461-particle drop (the iteration
  // cap hit every sub-step, 105 m/s at t = 24 ms); at 2 it relaxes to a few mm/s.
  double dfsph_support_ratio = 2.0;
  double amplitude = 0.1;        // initial l = 2 deformation rate, as a fraction of R per 1/omega
  double periods = 3.0;          // simulated time in periods of the theoretical frequency
  double relax_periods = 1.5;    // at rest with relax_viscosity first (see droplet.cpp)
  double relax_viscosity = 0.1;  // Pa s
  std::string series_csv;        // where to write t/T, q, kinetic energy / mode's ("" for nowhere)
};
CaseResult run_droplet(const DropletConfig& config, std::ostream& progress);

// A box of density rho_b floating in a square tank of still water (floating_box.cpp): the draft,
// the water's still level (from its mass over rho0, and the box's submerged part: mass_level)
// less the box's lowest corner, averaged from settle_time to end_time, against Archimedes'
// rho_b / rho0 of its height. Also listed: the draft from the top particles' height plus d/2 near
// the walls (a gauge's), and from the zero of the pressure fitted there, with its slope.
struct FloatingBoxConfig {
  int particles = 5000;
  unsigned perturb_seed = 0;  // perturb_positions after seeding
  DtPolicy policy = DtPolicy::adaptive;
  double solver = 0;           // the parameter `solver`: 0 mueller2003, 1 dfsph
  double tank_width = 0.4;     // m, square
  double depth = 0.25;         // still water, m (the tank twice as high)
  double half_width = 0.10;    // the box's half edge across (x and z), m
  double half_height = 0.05;   // its half height (y), m
  double density = 500;        // rho_b, kg/m^3
  double rest_density = 1000;  // rho0
  double lift = 0.3;           // released this fraction of the expected draft too high
  double settle_time = 0.8;    // s
  double end_time = 1.2;       // s
};
CaseResult run_floating_box(const FloatingBoxConfig& config, std::ostream& progress);

// A fixed body fully under still water (submerged_body.cpp): the fluid's vertical force on it,
// averaged from settle_time to end_time, against the weight of the water it displaces, rho0 g V
// (Archimedes). A sphere of `radius`, a capsule of `radius` with a segment 2 half_length along
// y, or a box: a cube of edge 2 radius. The tank and the body as in tests/sim/bodies_flow_test.cpp
// (SubmergedBody): water 0.35 m deep, the body's centre 0.18 m under its surface.
struct SubmergedBodyConfig {
  int particles = 5000;
  unsigned perturb_seed = 0;  // perturb_positions after seeding
  DtPolicy policy = DtPolicy::adaptive;
  double solver = 0;  // the parameter `solver`: 0 mueller2003, 1 dfsph
  BodyShape shape = BodyShape::sphere;
  double radius = 0.07;        // m (a capsule's 0.05, a cube's half edge 0.06: see sweep.cpp)
  double half_length = 0.06;   // a capsule's, m
  double tank_width = 0.4;     // m, square
  double tank_height = 0.5;    // m
  double water_top = 0.1;      // m, the tank's centre at 0
  double centre_y = -0.08;     // the body's centre, m
  double rest_density = 1000;  // rho0
  double settle_time = 0.8;    // s
  double end_time = 1.6;       // s
};
CaseResult run_submerged_body(const SubmergedBodyConfig& config, std::ostream& progress);
// The case's name in the results: submerged_box, submerged_sphere or submerged_capsule.
const char* submerged_case_name(BodyShape shape);

// omega^2 = 8 sigma / (rho R^3): the l = 2 mode of an inviscid drop (Rayleigh 1879, Lamb 1932).
double droplet_omega(double sigma, double rho, double radius);

}  // namespace sph::report
