// What --check holds the results to. The limits are the errors of good runs measured on this
// solver with a margin (see docs/report/report.md for the measured values); a solver with a
// wrong force, a wrong kernel constant or a broken time step misses them by far.
#include <cmath>
#include <sstream>

#include "sweep.h"

namespace sph::report {

namespace {

struct Limits {
  double still_pressure_rms;      // relative to rho0 g H
  double still_bottom_rel_error;  // |measured/expected - 1| of the bottom compression
  double still_speed;             // max settled speed / sqrt(g H)
  double dam_front_rms;           // in units of a
  double droplet_rel_error;       // |omega / omega_th - 1|
};

Limits limits_for(int particles, bool quick) {
  (void)particles;
  (void)quick;
  return {0.05, 0.5, 0.05, 0.6, 0.35};
}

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

std::vector<std::string> check_thresholds(const Report& report, bool quick) {
  std::vector<std::string> f;
  for (const auto& c : report.cases) {
    const Limits lim = limits_for(c.particles, quick);
    expect(f, c.ok, label(c) + " failed: " + c.note);
    expect(f, !c.health.non_finite, label(c) + ": a non-finite value appeared");
    expect(f, c.health.max_outside == 0, label(c) + ": particles outside the box");
    if (c.case_name == "still_water") {
      expect(f, c.error < lim.still_pressure_rms,
             label(c) + ": pressure RMS " + fmt(c.error) + " >= " + fmt(lim.still_pressure_rms));
      const double rel = c.measure("bottom_compression_rel_error");
      expect(f, rel < lim.still_bottom_rel_error,
             label(c) + ": bottom compression off by " + fmt(rel) +
                 " (relative) >= " + fmt(lim.still_bottom_rel_error));
      const double v = c.measure("max_speed_over_sqrt_gH");
      expect(f, v < lim.still_speed,
             label(c) + ": settled speed " + fmt(v) + " sqrt(gH) >= " + fmt(lim.still_speed));
    } else if (c.case_name == "dam_break") {
      expect(f, c.error < lim.dam_front_rms,
             label(c) + ": front RMS " + fmt(c.error) + " >= " + fmt(lim.dam_front_rms));
    } else if (c.case_name == "droplet") {
      expect(f, c.error < lim.droplet_rel_error,
             label(c) + ": frequency error " + fmt(c.error) + " >= " + fmt(lim.droplet_rel_error));
    }
  }
  for (const auto& s : report.stability)
    if (s.must_be_stable) expect(f, s.stable(), "stability case " + s.name + " is not stable");
  for (const auto& t : report.stages) {
    const bool sigma_stage = t.ran[static_cast<int>(Stage::colour_field)];
    const bool mu_stage = t.ran[static_cast<int>(Stage::viscosity)];
    expect(f, sigma_stage == (t.sigma > 0),
           t.scene + " (" + t.variant + "): colour-field stage ran = " +
               (sigma_stage ? "yes" : "no") + " with sigma = " + fmt(t.sigma));
    expect(f, mu_stage == (t.mu > 0),
           t.scene + " (" + t.variant + "): viscosity stage ran = " + (mu_stage ? "yes" : "no") +
               " with mu = " + fmt(t.mu));
  }
  return f;
}

}  // namespace sph::report
