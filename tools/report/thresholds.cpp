// What --check holds the results to: the figures the README states ("Where it stands"), each at
// the figure plus 1.5 times its spread, at the resolutions it was measured at.
//
// The runs are deterministic (the same figures at 1, 2 and 3 threads and over repeated runs), but
// the flows are chaotic: moving the initial positions by a few float ulps (--perturb) moves the
// figures as much as a new summation order in a pair loop does. The spread is therefore measured
// that way: the quick run with --perturb 0-5 at both time-step policies (twelve runs). The quick
// run is gated at the median of its six adaptive runs plus 1.5 times the range of the twelve.
// The full sweep has one run per particle count and policy (perturbed full sweeps cost too
// much), so it is gated at the end of its measured range plus 1.5 times the quick run's range,
// the spread at the lowest resolution; the relaxed drop's, which settles with resolution, was
// measured at 1021, 2007 and 3911 particles too. The figures: docs/report/report.md (the full
// sweep) and the README ("What holds these figures"). Each gate holds the runs of one solver
// (Gate::solver); DFSPH's are the quick run's only.
#include <algorithm>
#include <cmath>
#include <map>
#include <sstream>

#include "sweep.h"

namespace sph::report {

namespace {

enum class Sweep { quick, full, both };

// One figure of one case: its value must lie in [lo, hi]. A measure that is missing (NaN) fails.
struct Gate {
  const char* case_name;
  // A CaseResult::measure name, "error" for CaseResult::error, or "max_density_error" for the
  // run's largest (rho - rho0) / rho0 (Health::max_density_error).
  const char* measure;
  double lo, hi;
  Sweep sweep;
  int min_particles, max_particles;    // the resolutions the figure holds at
  const char* what;                    // what the value is, for the message
  const char* solver = "mueller2003";  // the runs it holds (CaseResult::solver)
  bool adaptive_only = false;          // measured on the adaptive policy only
};

constexpr int kAny = 1 << 30;

// floating_box's gates are with the other cases' below (the quick run at 4600 particles, adaptive
// only: six runs, --perturb 0-5).

// In the comments: full = the full sweep's range over the counts gated; quick = the twelve quick
// runs' range, with the median of the adaptive six; r = that range.
constexpr Gate kGates[] = {
    // Still water, 468-4225 particles. Pressure RMS of rho0 g H: full 0.028-0.045; quick
    // 0.032-0.066, median 0.039 (r = 0.034). Fitted scale s in p = s rho0 g (H - y): full
    // 1.044-1.070; quick 1.049-1.108, median 1.062 (r = 0.060). Mueller's half pressure force
    // gave 2.1-2.35; a pressure force 20% weak gave 1.35. Shape RMS (what the scale leaves): full
    // 0.009-0.021; quick 0.010-0.022, median 0.016 (r = 0.012).
    {"still_water", "error", 0, 0.096, Sweep::full, 0, kAny, "pressure RMS / (rho0 g H)"},
    {"still_water", "error", 0, 0.090, Sweep::quick, 0, kAny, "pressure RMS / (rho0 g H)"},
    {"still_water", "pressure_scale", 0.954, 1.16, Sweep::full, 0, kAny,
     "pressure scale s (p = s rho0 g (H - y))"},
    {"still_water", "pressure_scale", 0.973, 1.152, Sweep::quick, 0, kAny,
     "pressure scale s (p = s rho0 g (H - y))"},
    {"still_water", "pressure_shape_rms", 0, 0.039, Sweep::full, 0, kAny,
     "pressure shape RMS (after the scale)"},
    {"still_water", "pressure_shape_rms", 0, 0.034, Sweep::quick, 0, kAny,
     "pressure shape RMS (after the scale)"},
    // Bottom compression against g H / k: full 0.007-0.065; quick (profile averaged over 0.05 s,
    // not 0.1) 0.007-0.110, median 0.055 (r = 0.103).
    {"still_water", "bottom_compression_rel_error", 0, 0.22, Sweep::full, 0, kAny,
     "bottom compression error against g H / k"},
    {"still_water", "bottom_compression_rel_error", 0, 0.21, Sweep::quick, 0, kAny,
     "bottom compression error against g H / k"},
    // Largest speed after settling in the 0.19 m column, m/s: full 0.062-0.133; quick
    // 0.102-0.155, median 0.127 (r = 0.053).
    {"still_water", "max_speed_settled", 0, 0.21, Sweep::full, 0, kAny,
     "largest settled speed (m/s)"},
    {"still_water", "max_speed_settled", 0, 0.206, Sweep::quick, 0, kAny,
     "largest settled speed (m/s)"},
    // The walls' put-back (wall_penetration_over_d, in the tables) is not gated: a particle
    // moves about 0.01 h per sub-step under the sound limit, so walls without their ghosts (the
    // collision alone) put particles back by 0.023 d in the quick dam break, 0.018 d with
    // them. The walls are held by the still-water pressure and the dam-break front instead,
    // which both miss their gates without the ghosts.

    // Dam break against Martin & Moyce's front. Front RMS of Z: full 0.248-0.358 at 1024-16000
    // particles; quick (637 particles, below the README's 1k) 0.192-0.219, median 0.216
    // (r = 0.028). The front at their last T = 3.33: full Z = 4.50-4.65 (the data: 4.11); quick
    // 4.401-4.473, median 4.459 (r = 0.072). The quick figures are those of the column exactly
    // a wide (fluid_fill.h: the block faces on cell faces; before, the 637 particles' column was
    // 1.029a wide and led by 0.04 more).
    {"dam_break", "error", 0, 0.38, Sweep::full, 1000, kAny, "front RMS of Z"},
    {"dam_break", "error", 0, 0.257, Sweep::quick, 0, kAny, "front RMS of Z"},
    {"dam_break", "Z_at_last_reference_T", 4.44, 4.71, Sweep::full, 1000, kAny,
     "front Z at T = 3.33"},
    {"dam_break", "Z_at_last_reference_T", 4.351, 4.566, Sweep::quick, 0, kAny,
     "front Z at T = 3.33"},
    // The quick run's lead over the data and what is left after it: dT 0.1531-0.1718, median
    // 0.1694 (r = 0.0187); RMS after the shift 0.0327-0.0370, median 0.0359 (r = 0.0042); front
    // speed dZ/dT over the data's T range 1.183-1.204, median 1.201 (r = 0.021; the data's
    // 1.124). Measured with --cases dam_break over the same twelve runs (the front RMS and Z
    // above too).
    {"dam_break", "time_shift", 0.141, 0.197, Sweep::quick, 0, kAny,
     "front's lead dT over the data"},
    {"dam_break", "rms_after_shift", 0, 0.0422, Sweep::quick, 0, kAny,
     "front RMS after the best time shift"},
    {"dam_break", "front_speed", 1.169, 1.233, Sweep::quick, 0, kAny, "front speed dZ/dT"},

    // Droplet, 461-3911 particles. The l = 2 frequency against Rayleigh's: full 0.021-0.109;
    // quick (461 particles over 2 periods, not 2.5) 0.052-0.133, median 0.108 (r = 0.081).
    {"droplet", "error", 0, 0.23, Sweep::both, 0, kAny, "frequency error |omega/omega_th - 1|"},
    // The sinusoid fit's R^2: full 0.963-0.997; quick 0.940-0.998, median 0.991 (r = 0.058).
    {"droplet", "fit_r_squared", 0.875, 1, Sweep::full, 0, kAny, "fit R^2"},
    {"droplet", "fit_r_squared", 0.904, 1, Sweep::quick, 0, kAny, "fit R^2"},
    // The drop stays calm: kinetic energy over the mode's, mean full 1.47-2.56, quick 1.95-2.71,
    // median 2.22 (r = 0.76); largest full 2.15-6.34, quick 2.70-4.21, median 3.30 (r = 1.51).
    // Mueller's colour-field force boiled: 580-2200.
    {"droplet", "run_ke_over_mode_ke", 0, 3.7, Sweep::full, 0, kAny,
     "mean kinetic energy over the mode's (the drop boils above)"},
    {"droplet", "run_ke_over_mode_ke", 0, 3.36, Sweep::quick, 0, kAny,
     "mean kinetic energy over the mode's (the drop boils above)"},
    {"droplet", "run_ke_max_over_mode_ke", 0, 8.6, Sweep::full, 0, kAny,
     "largest kinetic energy over the mode's (the drop heats up above)"},
    {"droplet", "run_ke_max_over_mode_ke", 0, 5.57, Sweep::quick, 0, kAny,
     "largest kinetic energy over the mode's (the drop heats up above)"},
    // The relaxed drop's inner pressure over 2 sigma / R (before the policy applies, so the same
    // at both): 1.122-1.238 at 1021-3911 particles, where relaxations from positions moved by
    // 1 nm span 1.137-1.175 (1021), 1.120-1.122 (2007), 1.237-1.243 (3911); at 461 (R = 1.6 h,
    // the surface layer is much of the drop) quick 1.539-1.713, median 1.621 (r = 0.174).
    {"droplet", "laplace_pressure_ratio", 1.065, 1.30, Sweep::both, 1000, kAny,
     "relaxed inner pressure over 2 sigma/R"},
    {"droplet", "laplace_pressure_ratio", 1.36, 1.88, Sweep::both, 0, 999,
     "relaxed inner pressure over 2 sigma/R"},
    // The free drop's drift (its centre of mass; the surface force is not pairwise), m/s: full
    // 2.6-12.6 mm/s at 1021-3911 particles; at 461 quick 8.4-14.6, median 12.8 (r = 6.2). At 461
    // the full sweep's own settings (2.5 periods), eleven runs at --perturb 0-10 gave 8.3-15.8
    // (frequency errors 0.033-0.106); a variant of the force loop that differed from this code
    // only in its rounding (2026-12-24) gave 22.2 unperturbed and 6.8-22.2 over the same eleven
    // (frequency errors 0.030-0.309, two above 0.2). The gate at 461 is that variant's median plus
    // 1.5 r (11.5 + 1.5 x 15.4 mm/s): round-off alone reaches 22 mm/s, and the 461-particle
    // Mueller drop is gated at one seed, not at every one.
    {"droplet", "drift_speed_max", 0, 0.020, Sweep::both, 1000, kAny,
     "drift of the centre of mass (m/s)"},
    {"droplet", "drift_speed_max", 0, 0.035, Sweep::both, 0, 999,
     "drift of the centre of mass (m/s)"},

    // Floating box (floating_box.cpp), 4600 particles, the six adaptive runs at --perturb 0-5,
    // gated at their median plus 1.5 r. The draft from the still level the water's mass gives
    // (M / rho0 and the box's submerged part: measures.h, mass_level) over the expected 0.05 m:
    // Müller 0.9394-0.9736, median 0.9630 (r = 0.0342); DFSPH 0.9711-0.9810, median 0.9747
    // (r = 0.0099). The same runs as a gauge at the walls reads it (the top particles plus d/2,
    // which stand under the mass's level: the free surface's layers pack closer than d;
    // docs/design.md, "Solid bodies"): Müller 0.7789-0.8106, median 0.7947 (r = 0.0317); DFSPH
    // 0.9123-0.9208, median 0.9162 (r = 0.0085). The box's largest tilt after settling, degrees:
    // Müller 0.400-0.957, median 0.908 (r = 0.557); DFSPH 0.052-0.093, median 0.080 (r = 0.041).
    // Measured in session 15, after the bodies took the walls' slip (free slip here, the
    // parameter's default; bodies.h: Bodies::friction_velocities). With the body's own velocity
    // in the viscosity (half slip) they were Müller 0.9178-0.9418 (gauge 0.7577-0.7942) and DFSPH
    // 0.9884-0.9921 (gauge 0.9255-0.9318). The draft read on N d^3 instead of M / rho0
    // (m = 0.94 rho0 d^3 for Müller's kernels) read Müller's at 1.30; with a face split between
    // body and fluid by round-off (bodies.h: Bodies::face_tolerance) the box tipped by 37-42
    // degrees. No fluid inside the box after any step.
    {"floating_box", "draft_over_expected", 0.912, 1.014, Sweep::quick, 0, kAny,
     "draft / expected draft (the level from the water's mass)"},
    {"floating_box", "gauge_draft_over_expected", 0.747, 0.842, Sweep::quick, 0, kAny,
     "draft / expected draft (the level at the walls)"},
    {"floating_box", "tilt_max_settled_deg", 0, 1.74, Sweep::quick, 0, kAny,
     "largest tilt after settling (degrees)"},
    {"floating_box", "fluid_inside_body", 0, 0, Sweep::quick, 0, kAny,
     "fluid particles inside the box (summed over the steps)"},
    {"floating_box", "draft_over_expected", 0.960, 0.989, Sweep::quick, 0, kAny,
     "draft / expected draft (the level from the water's mass)", "dfsph"},
    {"floating_box", "gauge_draft_over_expected", 0.903, 0.929, Sweep::quick, 0, kAny,
     "draft / expected draft (the level at the walls)", "dfsph"},
    {"floating_box", "tilt_max_settled_deg", 0, 0.141, Sweep::quick, 0, kAny,
     "largest tilt after settling (degrees)", "dfsph"},
    {"floating_box", "fluid_inside_body", 0, 0, Sweep::quick, 0, kAny,
     "fluid particles inside the box (summed over the steps)", "dfsph"},

    // The fixed bodies under water (submerged_body.cpp), 5000 and 10,000 particles, adaptive:
    // the issue's Archimedes figure itself, not a measured spread. Force over rho0 g V in the
    // full sweep (docs/report, fb61027) at 5000 / 10,000: DFSPH box 0.987 / 0.971, sphere 1.025 /
    // 1.012, capsule 1.020 / 1.007, held to 5%; Müller's solver box 0.937 / 0.915, sphere 1.011 /
    // 0.946, capsule 0.954 / 0.984, held to 10% (its figures in this tank scatter with the
    // resolution by more than the shape does; docs/design.md, "Solid bodies"). Fluid inside
    // after a step fails the case itself (flag_body_failures), which check_case holds.
    {"submerged_box", "error", 0, 0.05, Sweep::both, 4000, kAny, "|F / (rho0 g V) - 1|", "dfsph"},
    {"submerged_sphere", "error", 0, 0.05, Sweep::both, 4000, kAny, "|F / (rho0 g V) - 1|",
     "dfsph"},
    {"submerged_capsule", "error", 0, 0.05, Sweep::both, 4000, kAny, "|F / (rho0 g V) - 1|",
     "dfsph"},
    {"submerged_box", "error", 0, 0.10, Sweep::both, 4000, kAny, "|F / (rho0 g V) - 1|"},
    {"submerged_sphere", "error", 0, 0.10, Sweep::both, 4000, kAny, "|F / (rho0 g V) - 1|"},
    {"submerged_capsule", "error", 0, 0.10, Sweep::both, 4000, kAny, "|F / (rho0 g V) - 1|"},

    // DFSPH, quick run only (the full sweep's DFSPH figures are in docs/report, not gated yet),
    // at 468/637/461 particles; the same method: twelve runs, --perturb 0-5 at both policies,
    // gated at the median of the adaptive six plus 1.5 r, except where the droplet says otherwise.
    // Still water (the pressure is both solves' stiffness, dfsph_solver.h). Pressure RMS of
    // rho0 g H: 0.0180-0.0216, median 0.0184 (r = 0.0036). Scale s: 0.9765-0.9944, median 0.9887
    // (r = 0.0179). Shape RMS: 0.0165-0.0177, median 0.0172 (r = 0.0011). Largest settled speed,
    // m/s: 0.0101-0.0215, median 0.0191 (r = 0.0114). The bottom compression against g H / k
    // does not apply (incompressible: the density solve holds the compression near its
    // tolerance); instead the run's largest compression (rho - rho0) / rho0: 0.0003-0.0020,
    // median 0.0009 (r = 0.0017).
    {"still_water", "error", 0, 0.024, Sweep::quick, 0, kAny, "pressure RMS / (rho0 g H)", "dfsph"},
    {"still_water", "pressure_scale", 0.962, 1.016, Sweep::quick, 0, kAny,
     "pressure scale s (p = s rho0 g (H - y))", "dfsph"},
    {"still_water", "pressure_shape_rms", 0, 0.019, Sweep::quick, 0, kAny,
     "pressure shape RMS (after the scale)", "dfsph"},
    {"still_water", "max_speed_settled", 0, 0.036, Sweep::quick, 0, kAny,
     "largest settled speed (m/s)", "dfsph"},
    {"still_water", "max_density_error", 0, 0.0034, Sweep::quick, 0, kAny,
     "largest compression (rho - rho0) / rho0", "dfsph"},
    // Dam break (the column exactly a wide, as Müller's above). Raw front RMS: 0.2786-0.2839,
    // median 0.2794 (r = 0.0053). Front Z at T = 3.33: 4.5175-4.5278, median 4.5209
    // (r = 0.0103). Its lead dT: 0.2209-0.2249, median 0.2213 (r = 0.0040). Front speed dZ/dT
    // over the data's T range: 1.2247-1.2286, median 1.2283 (r = 0.0039; the data's 1.124).
    // Measured again with the front and height to the particles' extent (Simulation::cell), the
    // twelve runs all within these gates (raw RMS 0.2769-0.2823, Z 4.5157-4.5260, dT
    // 0.2195-0.2235, dZ/dT 1.2247-1.2286) but the RMS after the shift: 0.03796-0.03819, the
    // adaptive six's median 0.03814 (r = 0.00023), so its gate is 0.0385. The fixed runs (a
    // constant 1.58 ms against the adaptive 1.08 ms) lead a little more. The largest
    // compression, where the fluid strikes the far wall, is not gated.
    {"dam_break", "error", 0, 0.287, Sweep::quick, 0, kAny, "raw front RMS of Z", "dfsph"},
    {"dam_break", "Z_at_last_reference_T", 4.506, 4.536, Sweep::quick, 0, kAny,
     "front Z at T = 3.33", "dfsph"},
    {"dam_break", "time_shift", 0.215, 0.227, Sweep::quick, 0, kAny,
     "front's lead dT over the data", "dfsph"},
    {"dam_break", "rms_after_shift", 0, 0.0385, Sweep::quick, 0, kAny,
     "front RMS after the best time shift", "dfsph"},
    {"dam_break", "front_speed", 1.222, 1.234, Sweep::quick, 0, kAny, "front speed dZ/dT", "dfsph"},
    // Droplet: the fixed policy's constant step (3.1 ms, the surface-tension limit at rest)
    // against the adaptive run's output interval (1.3 ms) moves the drop differently from
    // round-off, so these gates take the six adaptive runs' range and hold adaptive runs only
    // (the fixed six: R^2 0.983-0.996, frequency error 0.0002-0.047, mean kinetic energy
    // 1.58-1.73 times the mode's). Frequency error: 0.0012-0.0632, median 0.0111 (r = 0.0620):
    // one seed of six is far from the others, as the summation order of the solves moves it.
    // R^2: 0.976-0.996, median 0.994 (r = 0.020). Kinetic energy over the mode's, mean:
    // 1.48-1.80, median 1.61 (r = 0.32); largest: 2.69-3.53, median 3.22 (r = 0.85). Drift, m/s:
    // 0.0020-0.0074, median 0.0046 (r = 0.0054). The relaxed drop over 2 sigma/R (before the
    // policy applies): 0.903-1.071, median 1.052 (r = 0.169).
    {"droplet", "error", 0, 0.104, Sweep::quick, 0, kAny, "frequency error |omega/omega_th - 1|",
     "dfsph", true},
    {"droplet", "fit_r_squared", 0.963, 1, Sweep::quick, 0, kAny, "fit R^2", "dfsph", true},
    {"droplet", "run_ke_over_mode_ke", 0, 2.09, Sweep::quick, 0, kAny,
     "mean kinetic energy over the mode's (the drop boils above)", "dfsph", true},
    {"droplet", "run_ke_max_over_mode_ke", 0, 4.50, Sweep::quick, 0, kAny,
     "largest kinetic energy over the mode's (the drop heats up above)", "dfsph", true},
    {"droplet", "drift_speed_max", 0, 0.0126, Sweep::quick, 0, kAny,
     "drift of the centre of mass (m/s)", "dfsph", true},
    {"droplet", "laplace_pressure_ratio", 0.799, 1.306, Sweep::quick, 0, kAny,
     "relaxed inner pressure over 2 sigma/R", "dfsph", true},
};

// Dam break across resolutions: the front RMS stays flat (README). A pressure gradient that was
// not the density kernel's made it grow with resolution, 0.30-0.37 at 1k to 0.64-0.79 at 8k.
// Largest minus smallest front RMS of one policy over the runs at 1000 particles and more:
// 0.098 (adaptive) and 0.108 (fixed) from 1k to 16k; plus 1.5 times the quick front's r.
constexpr double kDamFlatness = 0.13;

// A stage the scene leaves out takes no time; a term that is on adds an acceleration, measured by
// its effect on a probe where it must act (scene_stages.h: measure_term_effect). The smallest is
// viscosity on the droplet scene (mu = 0.05 Pa s): measured 7e-4 m/s^2 RMS at the quick run's
// 2000 particles, 8e-4 at the scene's 8000 (nu (pi/R)^2 U = 8e-4 inside the ball). A stage whose
// result is lost gives exactly 0.
constexpr double kTermEffectFloor = 1e-4;  // m/s^2

void expect(std::vector<std::string>& failures, bool ok, const std::string& what) {
  if (!ok) failures.push_back(what);
}

std::string label(const CaseResult& c) {
  std::ostringstream s;
  s << c.case_name << " (" << c.solver << ", " << c.particles << " particles, "
    << to_string(c.policy) << ")";
  return s.str();
}

std::string fmt(double v) {
  std::ostringstream s;
  s.precision(3);
  s << v;
  return s.str();
}

bool applies(const Gate& g, const CaseResult& c, bool quick) {
  if (c.case_name != g.case_name || c.solver != g.solver) return false;
  if (g.adaptive_only && c.policy != DtPolicy::adaptive) return false;
  if (g.sweep != Sweep::both && (g.sweep == Sweep::quick) != quick) return false;
  return c.particles >= g.min_particles && c.particles <= g.max_particles;
}

void check_case(std::vector<std::string>& f, const CaseResult& c, bool quick) {
  expect(f, c.ok, label(c) + " failed: " + c.note);
  expect(f, !c.health.non_finite, label(c) + ": a non-finite value appeared");
  // Holds while the boundary stage clamps; fails if a particle leaves the box unclamped.
  expect(f, c.health.max_outside == 0, label(c) + ": particles outside the box");
  for (const Gate& g : kGates) {
    if (!applies(g, c, quick)) continue;
    const std::string m = g.measure;
    const double v = m == "error"               ? c.error
                     : m == "max_density_error" ? c.health.max_density_error
                                                : c.measure(m);
    const bool ok = std::isfinite(v) && v >= g.lo && v <= g.hi;
    const std::string range = !std::isfinite(v) ? "(not measured)"
                              : v > g.hi        ? "above " + fmt(g.hi)
                                                : "below " + fmt(g.lo);
    expect(f, ok, label(c) + ": " + g.what + " " + fmt(v) + " " + range);
  }
}

// Müller's solver only: DFSPH's full sweep has not been measured yet.
void check_dam_flatness(std::vector<std::string>& f, const Report& report) {
  std::map<DtPolicy, std::pair<const CaseResult*, const CaseResult*>> extremes;  // min, max
  for (const auto& c : report.cases) {
    if (c.case_name != "dam_break" || c.solver != "mueller2003" || c.particles < 1000 ||
        !std::isfinite(c.error))
      continue;
    auto& [lo, hi] = extremes[c.policy];
    if (!lo || c.error < lo->error) lo = &c;
    if (!hi || c.error > hi->error) hi = &c;
  }
  for (const auto& [policy, e] : extremes) {
    const auto [lo, hi] = e;
    expect(f, hi->error - lo->error <= kDamFlatness,
           "dam_break (mueller2003, " + to_string(policy) +
               "): front RMS not flat across resolutions: " + fmt(lo->error) + " at " +
               std::to_string(lo->particles) + " particles, " + fmt(hi->error) + " at " +
               std::to_string(hi->particles) + " (more than " + fmt(kDamFlatness) + " apart)");
  }
}

void check_stability(std::vector<std::string>& f, const StabilityResult& s) {
  if (!s.must_be_stable) return;
  expect(f, s.stable(), "stability case " + s.name + " is not stable");
  // Cut short (its CPU budget) or behind the time its steps asked for (the sub-step cap, or the
  // guard giving up): it did not show what it is there to show.
  expect(f, s.failure.empty(), "stability case " + s.name + ": " + s.failure);
  expect(f, s.health.sim_time >= (1 - 1e-3) * s.requested_time,
         "stability case " + s.name + " simulated " + fmt(s.health.sim_time) + " s of the " +
             fmt(s.requested_time) + " s its steps asked for");
}

void check_stages(std::vector<std::string>& f, const StageTiming& t) {
  const std::string who = t.scene + " (" + t.variant + ")";
  const int cf = static_cast<int>(Stage::colour_field);
  if (t.sigma == 0) {
    expect(
        f, !t.ran[cf] && t.stage_ms_total[cf] == 0,
        who + ": the colour-field stage ran (" + fmt(t.stage_ms_total[cf]) + " ms) with sigma = 0");
  } else {
    expect(f, t.ran[cf], who + ": the colour-field stage did not run with sigma = " + fmt(t.sigma));
    expect(f, t.surface_accel_rms > kTermEffectFloor,
           who + ": surface tension at sigma = " + fmt(t.sigma) + " adds " +
               fmt(t.surface_accel_rms) + " m/s^2 RMS (its stage did nothing)");
  }
  if (t.mu > 0)
    expect(f, t.viscous_accel_rms > kTermEffectFloor,
           who + ": viscosity at mu = " + fmt(t.mu) + " adds " + fmt(t.viscous_accel_rms) +
               " m/s^2 RMS (its loop did nothing)");
}

}  // namespace

std::vector<std::string> check_thresholds(const Report& report, bool quick) {
  std::vector<std::string> f;
  for (const auto& c : report.cases) check_case(f, c, quick);
  if (!quick) check_dam_flatness(f, report);
  for (const auto& s : report.stability) check_stability(f, s);
  for (const auto& t : report.stages) check_stages(f, t);
  return f;
}

}  // namespace sph::report
