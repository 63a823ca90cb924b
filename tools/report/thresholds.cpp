// What --check holds the results to: the figures the README states ("Where it stands"), each at
// the figure plus a margin for run-to-run noise, at the resolutions it was measured at. The runs
// are deterministic (the same figures at 1, 2 and 3 threads), so the noise is taken from what a
// small change of the run does: the adaptive and the fixed time-step policy at the same particle
// count. The figures and the spreads are in docs/report/report.md (the full sweep) and the README;
// the quick run's own figures, where it cannot reach the README's resolution or run length, are
// in the README too ("What holds these figures").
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
  const char* measure;  // a CaseResult::measure name, or "error" for CaseResult::error
  double lo, hi;
  Sweep sweep;
  int min_particles, max_particles;  // the resolutions the figure holds at
  const char* what;                  // what the value is, for the message
};

constexpr double kNone = HUGE_VAL;
constexpr int kAny = 1 << 30;

// Margins: "spread" = |adaptive - fixed| at one particle count.
constexpr Gate kGates[] = {
    // Still water. Full sweep, 468-4225 particles: pressure RMS 0.026-0.048 of rho0 g H (spread
    // up to 0.011), 0.06 = the README's 5% plus about the spread.
    {"still_water", "error", 0, 0.06, Sweep::both, 0, kAny, "pressure RMS / (rho0 g H)"},
    // Fitted scale s in p = s rho0 g (H - y): 1.04-1.08 (spread <= 0.017); quick 1.071 (fixed:
    // 1.062). Mueller's half pressure force gave 2.1-2.35; a pressure force 20% weak gives 1.3.
    {"still_water", "pressure_scale", 1.0, 1.12, Sweep::both, 0, kAny,
     "pressure scale s (p = s rho0 g (H - y))"},
    // What is left of the profile after the scale: 0.008-0.021.
    {"still_water", "pressure_shape_rms", 0, 0.05, Sweep::both, 0, kAny,
     "pressure shape RMS (after the scale)"},
    // Bottom compression against g H / k. Full sweep: 0.010-0.096 (spread up to 0.061, at 468
    // particles); 0.15 = the README's 10% plus about the spread at 1000 particles and up.
    {"still_water", "bottom_compression_rel_error", 0, 0.15, Sweep::full, 0, kAny,
     "bottom compression error against g H / k"},
    // Quick (468 particles, profile averaged over only 0.05 s): 0.103 (fixed: 0.054); not within
    // the README's 10%, gated at its own figure plus the spread.
    {"still_water", "bottom_compression_rel_error", 0, 0.18, Sweep::quick, 0, kAny,
     "bottom compression error against g H / k"},
    // Largest speed after settling, m/s, in the 0.19 m column: 0.058-0.152 (spread up to 0.037);
    // quick 0.110 (fixed 0.113). 0.18 = the README's 0.15 plus about the spread.
    {"still_water", "max_speed_settled", 0, 0.18, Sweep::both, 0, kAny,
     "largest settled speed (m/s)"},
    // Walls: how far the boundary stage put a particle back, in spacings d. 0-0.03 d measured; a
    // wall the fluid passes through lets it in by d or more. tests/sim holds 0.15 d at 2000.
    {"still_water", "wall_penetration_over_d", 0, 0.1, Sweep::both, 0, kAny,
     "farthest put back by the walls (d)"},
    {"dam_break", "wall_penetration_over_d", 0, 0.1, Sweep::both, 0, kAny,
     "farthest put back by the walls (d)"},

    // Dam break against Martin & Moyce's front. Full sweep, 1024-16000 particles: 0.25-0.35
    // (spread up to 0.02); 0.40 = the figure plus 2.5 times it.
    {"dam_break", "error", 0, 0.40, Sweep::full, 1000, kAny, "front RMS of Z"},
    // Quick (637 particles): 0.266 (fixed: 0.250); 0.30 = the figure plus twice the spread.
    {"dam_break", "error", 0, 0.30, Sweep::quick, 0, kAny, "front RMS of Z"},

    // Droplet, l = 2 frequency against Rayleigh's. Full sweep, 461-3911 particles: 0.03-0.11
    // (spread up to 0.01); quick (461 particles, 2 periods) 0.105 (fixed 0.100).
    {"droplet", "error", 0, 0.13, Sweep::both, 0, kAny, "frequency error |omega/omega_th - 1|"},
    // Sinusoid fit: R^2 0.94-0.99 (spread up to 0.007); quick 0.986 (fixed 0.990).
    {"droplet", "fit_r_squared", 0.925, 1, Sweep::full, 0, kAny, "fit R^2"},
    {"droplet", "fit_r_squared", 0.97, 1, Sweep::quick, 0, kAny, "fit R^2"},
    // The drop stays calm: mean kinetic energy over the mode's 1.4-2.7, largest 2.1-6.2 (spread
    // up to 0.6); quick 2.45 and 3.45 (fixed 2.46, 3.54). Mueller's force boiled: 580-2200.
    {"droplet", "run_ke_over_mode_ke", 0, 3.2, Sweep::both, 0, kAny,
     "mean kinetic energy over the mode's (the drop boils above)"},
    {"droplet", "run_ke_max_over_mode_ke", 0, 7.5, Sweep::full, 0, kAny,
     "largest kinetic energy over the mode's (the drop heats up above)"},
    {"droplet", "run_ke_max_over_mode_ke", 0, 4.5, Sweep::quick, 0, kAny,
     "largest kinetic energy over the mode's (the drop heats up above)"},
    // The relaxed drop's inner pressure over 2 sigma / R (the same in both policies: the drop
    // relaxes before the policy applies). 1000-3911 particles: 1.12-1.24. At 461 (R = 1.6 h) the
    // surface layer is a large part of the drop: 1.63, in the quick run too. A sigma 20% off
    // moves it by 20%.
    {"droplet", "laplace_pressure_ratio", 1.0, 1.35, Sweep::both, 1000, kAny,
     "relaxed inner pressure over 2 sigma/R"},
    {"droplet", "laplace_pressure_ratio", 1.45, 1.8, Sweep::both, 0, 999,
     "relaxed inner pressure over 2 sigma/R"},
    // The free drop's drift (its centre of mass), m/s: the surface force is not pairwise.
    // 2007 particles: up to 4 mm/s (README). At 461 the drift is larger: 12.4 mm/s (fixed 12.6).
    {"droplet", "drift_speed_max", 0, 0.005, Sweep::full, 1000, kAny,
     "drift of the centre of mass (m/s)"},
    {"droplet", "drift_speed_max", 0, 0.015, Sweep::both, 0, 999,
     "drift of the centre of mass (m/s)"},
};

// Dam break across resolutions: the front RMS stays flat (README: 0.25-0.35 from 1k to 16k).
// A pressure gradient that is not the density kernel's made it grow with resolution, 0.30-0.37 at
// 1k to 0.64-0.79 at 8k. Largest minus smallest front RMS of one policy over the runs at 1000
// particles and more; measured 0.10.
constexpr double kDamFlatness = 0.15;

// A stage the scene leaves out takes no time; a term that is on adds an acceleration, measured by
// its effect (scene_stages.h). The smallest measured: surface tension 6e-4 m/s^2 RMS on the
// rotating tank, viscosity 4e-3 on the droplet scene; round-off between the two runs is
// about 1e-6.
constexpr double kTermEffectFloor = 1e-4;  // m/s^2

void expect(std::vector<std::string>& failures, bool ok, const std::string& what) {
  if (!ok) failures.push_back(what);
}

std::string label(const CaseResult& c) {
  std::ostringstream s;
  s << c.case_name << " (" << c.particles << " particles, " << to_string(c.policy) << ")";
  return s.str();
}

std::string fmt(double v) {
  std::ostringstream s;
  s.precision(3);
  s << v;
  return s.str();
}

bool applies(const Gate& g, const CaseResult& c, bool quick) {
  if (c.case_name != g.case_name) return false;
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
    const double v = m == "error" ? c.error : c.measure(m);
    const bool ok = std::isfinite(v) && v >= g.lo && v <= g.hi;
    std::string range = g.lo == 0 ? "above " + fmt(g.hi)
                        : g.hi == kNone ? "below " + fmt(g.lo)
                                        : "outside [" + fmt(g.lo) + ", " + fmt(g.hi) + "]";
    expect(f, ok, label(c) + ": " + g.what + " " + fmt(v) + " " + range);
  }
}

void check_dam_flatness(std::vector<std::string>& f, const Report& report) {
  std::map<DtPolicy, std::pair<const CaseResult*, const CaseResult*>> extremes;  // min, max
  for (const auto& c : report.cases) {
    if (c.case_name != "dam_break" || c.particles < 1000 || !std::isfinite(c.error)) continue;
    auto& [lo, hi] = extremes[c.policy];
    if (!lo || c.error < lo->error) lo = &c;
    if (!hi || c.error > hi->error) hi = &c;
  }
  for (const auto& [policy, e] : extremes) {
    const auto [lo, hi] = e;
    expect(f, hi->error - lo->error <= kDamFlatness,
           "dam_break (" + to_string(policy) + "): front RMS not flat across resolutions: " +
               fmt(lo->error) + " at " + std::to_string(lo->particles) + " particles, " +
               fmt(hi->error) + " at " + std::to_string(hi->particles) + " (more than " +
               fmt(kDamFlatness) + " apart)");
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
    expect(f, !t.ran[cf] && t.stage_ms_total[cf] == 0,
           who + ": the colour-field stage ran (" + fmt(t.stage_ms_total[cf]) +
               " ms) with sigma = 0");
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
