// The sweep: which runs the quick and the full report make, the thresholds --check holds them to,
// and the driver that runs everything and writes the outputs.
#pragma once

#include <iosfwd>
#include <string>

#include "report_writer.h"

namespace sph::report {

struct SweepOptions {
  bool quick = false;
  bool check = false;
  bool validation = false, stability = false, dt_study = false, scenes = false;
  // Which validation cases run (--cases).
  bool still_water = true, dam_break = true, droplet = true, floating_box = true, submerged = true;
  std::string out_dir;
  std::string reference_csv;
  std::string scene_dir;
  std::string command;
  std::string started_utc;
  std::string self;                // this executable, for the child-process cases
  std::vector<std::string> notes;  // --note lines for the report's head
  double case_timeout_s = 300;     // a stability case running longer counts as hung
  // Overrides of the plan's particle counts and policies (empty: the plan's own).
  std::vector<int> still_counts, dam_counts, drop_counts;
  // The floating box's counts (its runs take the adaptive step only).
  std::vector<int> floating_counts;
  // The submerged bodies' counts (adaptive step only; the full sweep's three shapes, or the
  // sphere in the quick run, which otherwise has none).
  std::vector<int> submerged_counts;
  // DFSPH's dam-break counts (empty: in the full sweep without dam_counts 1k-32k, otherwise
  // dam_counts or the plan's).
  std::vector<int> dfsph_dam_counts;
  std::vector<DtPolicy> policies;
  // The values of the parameter `solver` every validation case runs with, in this order.
  std::vector<double> solvers{0, 1};
  unsigned perturb_seed = 0;  // the validation cases' perturb_positions (0: none)
  // The walls' slip in the still water and the dam break (the droplet has no walls).
  double wall_slip = Parameters{}.wall_slip;
  // The droplet's surface tension, N/m (water's by default): Rayleigh's frequency goes as
  // sqrt(sigma), so the droplet's frequency error at other values tells whether the oscillation
  // is the surface tension's (README, "Surface tension").
  double droplet_sigma = DropletConfig{}.surface_tension;
};

Report run_report(const SweepOptions& options, std::ostream& progress);

// Threshold checks of --check; each failure is a sentence. Public for the tests.
std::vector<std::string> check_thresholds(const Report& report, bool quick);

}  // namespace sph::report
