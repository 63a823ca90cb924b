// Writing the report: CSV tables, the Markdown report and the gnuplot figures.
#pragma once

#include <string>
#include <vector>

#include "fixed_step_study.h"
#include "scene_stages.h"
#include "stability.h"
#include "validation.h"

namespace sph::report {

// A validation run whose time series went to a CSV file (dam break: T,Z,H; droplet: t/T, q, ...).
struct SeriesRun {
  std::string solver;  // the parameter `solver`, by name
  int particles = 0;
  DtPolicy policy = DtPolicy::adaptive;
  std::string series_file;  // file name inside the output directory
};

struct Report {
  std::string command;  // how it was produced
  bool quick = false;
  std::string started_utc;
  double total_wall_s = 0;
  double load_start = -1, load_end = -1;  // 1-minute load average of the machine
  std::vector<CaseResult> cases;
  std::vector<SeriesRun> dam_break_runs;
  std::vector<SeriesRun> droplet_runs;
  std::vector<StabilityResult> stability;
  std::vector<DtLimitRow> dt_limits;
  int dt_probe_particles = 0, dt_probe_steps = 0;
  std::vector<StageTiming> stages;
  std::vector<std::string> threshold_failures;  // --check: what failed
  std::vector<std::string> setup;               // how each case is set up, one line each
  std::vector<std::string> notes;               // e.g. gnuplot missing
  std::vector<std::string> plots;               // PNG files written
};

void write_results_csv(const std::string& path, const std::vector<CaseResult>& cases);
void write_stability_csv(const std::string& path, const std::vector<StabilityResult>& rows);
void write_dt_limits_csv(const std::string& path, const std::vector<DtLimitRow>& rows);
void write_stages_csv(const std::string& path, const std::vector<StageTiming>& rows);
void write_markdown(const std::string& path, const Report& report);

// Writes the plot data and gnuplot scripts into `dir` and runs gnuplot. Returns the PNG files
// made; adds a note to the report when gnuplot is missing or fails.
std::vector<std::string> make_plots(const std::string& dir, const std::string& reference_csv,
                                    Report& report);

}  // namespace sph::report
