// sph-report: error against run time (still water, dam break, droplet over a sweep of particle
// counts and time-step policies), the stability suite, the fixed-step limit study and what each
// shipped scene leaves out. Writes CSV, Markdown and PNG into --out.
#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <ctime>
#include <filesystem>
#include <iostream>
#include <sstream>

#include "child_outcome.h"
#include "report_writer.h"
#include "sweep.h"

namespace {

using namespace sph::report;

std::string utc_now() {
  const std::time_t now = std::time(nullptr);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%d %H:%M UTC", std::gmtime(&now));
  return buf;
}

// The hidden child modes: one stability case or one fixed-step probe, result on stdout.
int run_child_mode(const std::string& name, bool quick, const FixedStepProbe& probe) {
  StabilityResult r;
  try {
    r = name == "fixed_step_probe" ? run_fixed_step_probe(probe)
                                   : run_stability_case(name, quick, std::cerr);
  } catch (const std::invalid_argument& e) {
    std::cerr << "sph-report: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    r.name = name;
    r.crashed = true;
    r.failure = std::string("exception: ") + e.what();
  }
  std::cout << to_key_values(r) << std::flush;
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "sph-report: measures the SPH solvers' error against run time (still water, dam break "
      "against Martin & Moyce 1952, l = 2 droplet), runs the stability suite on stiff and extreme "
      "settings, finds the largest stable fixed time step against stiffness, and times each "
      "shipped scene with and without its optional stages. Writes results.csv, stability.csv, "
      "dt_limits.csv, stages.csv, dambreak_<solver>_<particles>[_fixed].csv, report.md and PNG "
      "plots "
      "into --out."};
  SweepOptions opt;
  opt.reference_csv = SPH_REPORT_DATA_DIR "/dambreak_front_martin_moyce_1952.csv";
  opt.scene_dir = SPH_SOURCE_DIR "/scenes";
  std::string parts = "validation,stability,dt,scenes";
  app.add_flag("--quick", opt.quick, "small sweep (under 2 minutes) for CI");
  app.add_option("--out", opt.out_dir, "output directory (created if missing)")->required();
  app.add_flag("--check", opt.check,
               "exit with status 1 when a result misses its threshold (quick thresholds)");
  app.add_option("--parts", parts, "comma-separated subset of: validation, stability, dt, scenes")
      ->capture_default_str();
  app.add_option("--reference", opt.reference_csv, "Martin & Moyce T,Z data")
      ->check(CLI::ExistingFile)
      ->capture_default_str();
  app.add_option("--scenes", opt.scene_dir, "directory of shipped scene files")
      ->check(CLI::ExistingDirectory)
      ->capture_default_str();
  app.add_option("--timeout", opt.case_timeout_s, "seconds before a stability case counts as hung")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  app.add_option("--still-particles", opt.still_counts, "still-water particle counts (list)")
      ->check(CLI::PositiveNumber)
      ->delimiter(',');
  app.add_option("--dam-particles", opt.dam_counts, "dam-break particle counts (list)")
      ->check(CLI::PositiveNumber)
      ->delimiter(',');
  app.add_option("--dfsph-dam-particles", opt.dfsph_dam_counts,
                 "DFSPH's dam-break particle counts (list; default in the full sweep without "
                 "--dam-particles: 1000,2000,4000,8000,16000,32000)")
      ->check(CLI::PositiveNumber)
      ->delimiter(',');
  app.add_option("--droplet-particles", opt.drop_counts, "droplet particle counts (list)")
      ->check(CLI::PositiveNumber)
      ->delimiter(',');
  app.add_option("--floating-particles", opt.floating_counts,
                 "floating box particle counts (list; adaptive step only; default 5000 quick, "
                 "5000,10000 full)")
      ->check(CLI::PositiveNumber)
      ->delimiter(',');
  app.add_option("--submerged-particles", opt.submerged_counts,
                 "submerged bodies' particle counts (list; adaptive step only; default none "
                 "quick, 5000,10000 full; the quick run takes the sphere)")
      ->check(CLI::PositiveNumber)
      ->delimiter(',');
  std::vector<std::string> policies;
  app.add_option("--policies", policies, "dt policies to sweep: adaptive, fixed (list)")
      ->delimiter(',')
      ->check(CLI::IsMember({"adaptive", "fixed"}));
  std::string cases = "still_water,dam_break,droplet,floating_box,submerged";
  app.add_option("--cases", cases,
                 "comma-separated subset of the validation cases: still_water, dam_break, "
                 "droplet, floating_box, submerged (the fixed bodies under water)")
      ->capture_default_str();
  std::string solvers = "mueller2003,dfsph";
  app.add_option("--solvers", solvers,
                 "comma-separated pressure solvers every validation case runs with, in this "
                 "order: mueller2003, dfsph")
      ->capture_default_str();
  app.add_option("--perturb", opt.perturb_seed,
                 "move every coordinate of the validation cases' initial positions by up to 4 "
                 "float ulps, at random from this seed (0: not at all): how far round-off moves "
                 "the figures");
  app.add_option("--wall-slip", opt.wall_slip,
                 "the walls' tangential slip in the still water and the dam break: 1 free slip "
                 "(the default), 0 no slip (the parameter wall_slip)")
      ->check(CLI::Range(0.0, 1.0))
      ->capture_default_str();
  app.add_option("--droplet-sigma", opt.droplet_sigma,
                 "the droplet's surface tension, N/m: its frequency error against Rayleigh's "
                 "omega^2 = 8 sigma / (rho R^3) at other values than water's tells whether the "
                 "oscillation is the surface tension's")
      ->check(CLI::Range(1e-4, 10.0))
      ->capture_default_str();
  std::vector<std::string> notes;
  app.add_option("--note", notes, "a line for the report's head (e.g. the commit built)");
  // Child modes (used by the report itself to isolate crashes and hangs).
  std::string child_case;
  FixedStepProbe probe{1000, 1e-3, 1000, 300};
  app.add_option("--stability-case", child_case)->group("");
  app.add_option("--probe-k", probe.stiffness)->group("");
  app.add_option("--probe-dt", probe.dt)->group("");
  app.add_option("--probe-particles", probe.particles)->group("");
  app.add_option("--probe-steps", probe.steps)->group("");
  if (argc > 1 && std::string(argv[1]) == "--stability-case") {
    // The child mode does not need --out.
    app.get_option("--out")->required(false);
  }
  CLI11_PARSE(app, argc, argv);
  if (!child_case.empty()) return run_child_mode(child_case, opt.quick, probe);
  for (const auto& p : policies)
    opt.policies.push_back(p == "fixed" ? DtPolicy::fixed : DtPolicy::adaptive);

  opt.solvers.clear();
  {
    const auto names = sph::parameter_choices("solver");
    std::string known;
    for (const auto& n : names) known += (known.empty() ? "" : ", ") + std::string(n);
    std::istringstream solver_list(solvers);
    for (std::string name; std::getline(solver_list, name, ',');) {
      const auto it = std::find(names.begin(), names.end(), name);
      if (it == names.end()) {
        std::cerr << "sph-report: --solvers: unknown solver '" << name << "' (known: " << known
                  << ")\n";
        return 2;
      }
      const double value = static_cast<double>(it - names.begin());
      if (std::find(opt.solvers.begin(), opt.solvers.end(), value) == opt.solvers.end())
        opt.solvers.push_back(value);
    }
    if (opt.solvers.empty()) {
      std::cerr << "sph-report: --solvers: no solver named (known: " << known << ")\n";
      return 2;
    }
  }

  opt.still_water = opt.dam_break = opt.droplet = opt.floating_box = opt.submerged = false;
  {
    std::istringstream case_list(cases);
    for (std::string name; std::getline(case_list, name, ',');) {
      if (name == "still_water")
        opt.still_water = true;
      else if (name == "dam_break")
        opt.dam_break = true;
      else if (name == "droplet")
        opt.droplet = true;
      else if (name == "floating_box")
        opt.floating_box = true;
      else if (name == "submerged")
        opt.submerged = true;
      else {
        std::cerr << "sph-report: --cases: unknown case '" << name
                  << "' (known: still_water, dam_break, droplet, floating_box, submerged)\n";
        return 2;
      }
    }
  }

  std::istringstream list(parts);
  for (std::string part; std::getline(list, part, ',');) {
    if (part == "validation")
      opt.validation = true;
    else if (part == "stability")
      opt.stability = true;
    else if (part == "dt")
      opt.dt_study = true;
    else if (part == "scenes")
      opt.scenes = true;
    else {
      std::cerr << "sph-report: --parts: unknown part '" << part
                << "' (known: validation, stability, dt, scenes)\n";
      return 2;
    }
  }
  std::ostringstream command;
  command << "sph-report";
  for (int i = 1; i < argc; ++i) command << ' ' << argv[i];
  opt.command = command.str();
  opt.started_utc = utc_now();
  opt.self = self_executable();
  opt.notes = notes;

  try {
    std::filesystem::create_directories(opt.out_dir);
    const Report report = run_report(opt, std::cerr);
    std::cerr << "sph-report: wrote " << opt.out_dir << "/report.md in " << report.total_wall_s
              << " s\n";
    if (opt.check && !report.threshold_failures.empty()) {
      for (const auto& f : report.threshold_failures) std::cerr << "FAILED: " << f << "\n";
      return 1;
    }
  } catch (const std::exception& e) {
    std::cerr << "sph-report: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
