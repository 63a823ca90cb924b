// What --check holds the results to. The limits are what a sound weakly compressible SPH run of
// these set-ups reaches at the sweep's coarsest resolutions (a few hundred particles), with a
// margin; a solver with a wrong force, a wrong kernel constant, a broken wall or an unstable step
// misses them by far (for example: a column that does not stay at rest has settled speeds of
// order sqrt(g H) and pressure errors of order rho0 g H; a front that does not move has an RMS of
// about 2; no surface tension gives no oscillation to fit).
#include <cmath>
#include <sstream>

#include "sweep.h"

namespace sph::report {

namespace {

struct Limits {
  double still_shape_rms;                   // RMS of p - s rho0 g (H - y), relative to rho0 g H
  double still_scale_min, still_scale_max;  // the factor s itself
  double still_speed;                       // max settled speed / sqrt(g H)
  double dam_front_rms;                     // in units of a
  double droplet_rel_error;                 // |omega / omega_th - 1|
  double droplet_ke_ratio;                  // mean kinetic energy over the l = 2 mode's
  double droplet_ke_max_ratio;              // and its largest value in the run
  double droplet_laplace_min, droplet_laplace_max;  // inner pressure over 2 sigma / R
};

// The same limits for every resolution: the coarsest run of a sweep has to meet them too.
// The still-water pressure is held to its hydrostatic shape and to a factor s within [0.8, 1.25]
// of rho0 g (H - y). The pressure force -sum m (p_i + p_j)/rho_j grad W tends to -grad p; Mueller's
// (p_i + p_j)/(2 rho_j), used before, tends to -grad(p)/2 and gave s = 2.1-2.35, which this window
// catches.
constexpr Limits kLimits{
    .still_shape_rms = 0.1,  // wall layers lack part of their kernel: a few % of rho0 g H
    .still_scale_min = 0.8,
    .still_scale_max = 1.25,
    // Settled speeds of a few cm/s in a 0.2 m column: 0.04-0.12 sqrt(gH) measured over runs and
    // thread counts; a column that does not stay at rest reaches 1-5 sqrt(gH).
    .still_speed = 0.2,
    // Measured 0.23-0.34 from 600 to 16k particles (0.33-0.79, growing with resolution, before the
    // pressure force used the density kernel's gradient).
    .dam_front_rms = 0.5,
    // Continuum surface force, support ratio 3: 0.14 at the quick run's 461 particles (a drop
    // only 3.2 h across), 0.02-0.10 at 1000-4000. No surface tension gives no oscillation (~1).
    .droplet_rel_error = 0.3,
    // Mean 1.4-2.9, largest 2.6-7.8 (it creeps up at 1000 and 4000 particles). With Müller's
    // colour-field force the drop boiled: 580-2200.
    .droplet_ke_ratio = 10,
    .droplet_ke_max_ratio = 20,
    // Measured 1.1-1.2 at 1000-4000 particles, 1.67-1.87 at the quick run's 461 (R = 1.6 h).
    // Müller's force gave 3.6-5.4. (The mean takes p >= 0 as clamped; inside the drop p ~ 15 Pa,
    // so few are.)
    .droplet_laplace_min = 0.7,
    .droplet_laplace_max = 2.5,
};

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

}  // namespace

std::vector<std::string> check_thresholds(const Report& report, bool /*quick*/) {
  std::vector<std::string> f;
  for (const auto& c : report.cases) {
    const Limits& lim = kLimits;
    expect(f, c.ok, label(c) + " failed: " + c.note);
    expect(f, !c.health.non_finite, label(c) + ": a non-finite value appeared");
    expect(f, c.health.max_outside == 0, label(c) + ": particles outside the box");
    if (c.case_name == "still_water") {
      const double shape = c.measure("pressure_shape_rms");
      expect(f, shape < lim.still_shape_rms,
             label(c) + ": pressure profile not hydrostatic in shape, RMS " + fmt(shape) +
                 " >= " + fmt(lim.still_shape_rms));
      const double scale = c.measure("pressure_scale");
      expect(f, scale >= lim.still_scale_min && scale <= lim.still_scale_max,
             label(c) + ": pressure " + fmt(scale) + " times hydrostatic, outside [" +
                 fmt(lim.still_scale_min) + ", " + fmt(lim.still_scale_max) + "]");
      const double v = c.measure("max_speed_over_sqrt_gH");
      expect(f, v < lim.still_speed,
             label(c) + ": settled speed " + fmt(v) + " sqrt(gH) >= " + fmt(lim.still_speed));
    } else if (c.case_name == "dam_break") {
      expect(f, c.error < lim.dam_front_rms,
             label(c) + ": front RMS " + fmt(c.error) + " >= " + fmt(lim.dam_front_rms));
    } else if (c.case_name == "droplet") {
      expect(f, c.error < lim.droplet_rel_error,
             label(c) + ": frequency error " + fmt(c.error) + " >= " + fmt(lim.droplet_rel_error));
      const double ke = c.measure("run_ke_over_mode_ke");
      expect(f, ke < lim.droplet_ke_ratio,
             label(c) + ": kinetic energy " + fmt(ke) +
                 " x the mode's >= " + fmt(lim.droplet_ke_ratio) + " (the drop boils)");
      const double ke_max = c.measure("run_ke_max_over_mode_ke");
      expect(f, ke_max < lim.droplet_ke_max_ratio,
             label(c) + ": kinetic energy reached " + fmt(ke_max) +
                 " x the mode's >= " + fmt(lim.droplet_ke_max_ratio) + " (the drop heats up)");
      const double lp = c.measure("laplace_pressure_ratio");
      expect(f, lp > lim.droplet_laplace_min && lp < lim.droplet_laplace_max,
             label(c) + ": inner pressure " + fmt(lp) + " x 2 sigma/R outside [" +
                 fmt(lim.droplet_laplace_min) + ", " + fmt(lim.droplet_laplace_max) + "]");
    }
  }
  for (const auto& s : report.stability)
    if (s.must_be_stable) expect(f, s.stable(), "stability case " + s.name + " is not stable");
  for (const auto& t : report.stages) {
    const bool sigma_stage = t.ran[static_cast<int>(Stage::colour_field)];
    expect(f, sigma_stage == (t.sigma > 0),
           t.scene + " (" + t.variant + "): colour-field stage ran = " +
               (sigma_stage ? "yes" : "no") + " with sigma = " + fmt(t.sigma));
  }
  return f;
}

}  // namespace sph::report
