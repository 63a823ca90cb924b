#include "sweep.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <functional>
#include <ostream>
#include <sstream>

#include "child_outcome.h"

namespace sph::report {

namespace {

struct Plan {
  std::vector<StillWaterConfig> still;
  std::vector<DamBreakConfig> dam;
  std::vector<DropletConfig> drop;
  std::vector<FloatingBoxConfig> floating;
  std::vector<SubmergedBodyConfig> submerged;
  std::vector<double> dt_stiffness;
  int dt_particles = 1000;
  int dt_steps = 300;
};

// Adds one configuration per (count, policy): adaptive at every count, fixed at the first
// `fixed_counts` of them (the fixed step costs about as much as the adaptive one, so it is
// swept at the cheaper counts only).
template <class Config>
void add_runs(std::vector<Config>& out, const Config& base, const std::vector<int>& counts,
              std::size_t fixed_counts) {
  std::size_t k = 0;
  for (int n : counts) {
    Config c = base;
    c.particles = n;
    c.policy = DtPolicy::adaptive;
    out.push_back(c);
    if (k++ < fixed_counts) {
      c.policy = DtPolicy::fixed;
      out.push_back(c);
    }
  }
}

// A case's cost grows as N^(4/3) (N particles, steps ~ N^(1/3) by the time-step limits); the
// measured costs per case are in docs/design.md, "Report costs". Larger counts: --dam-particles
// (both solvers), --dfsph-dam-particles (DFSPH's dam break only).
Plan make_plan(const SweepOptions& o) {
  Plan plan;
  const std::vector<DtPolicy> both{DtPolicy::adaptive, DtPolicy::fixed};
  StillWaterConfig still;
  DamBreakConfig dam;
  DropletConfig drop;
  FloatingBoxConfig floating;
  still.perturb_seed = dam.perturb_seed = drop.perturb_seed = o.perturb_seed;
  floating.perturb_seed = o.perturb_seed;
  still.wall_slip = dam.wall_slip = o.wall_slip;
  drop.surface_tension = o.droplet_sigma;
  if (o.quick) {
    // Small and short: the whole quick report fits the test suite's 2-minute budget on 2 cores.
    still.settle_time = 0.4;  // long enough for the start's sloshing to die down (docs/design.md)
    still.measure_time = 0.05;
    drop.periods = 2.0;
    add_runs(plan.still, still, {500}, 0);
    add_runs(plan.dam, dam, {600}, 0);
    add_runs(plan.drop, drop, {500}, 0);  // 461 particles, the smallest the README states
    // d = 0.02 m: the 0.10 m high box's expected draft of 0.05 m is 2.5 d.
    add_runs(plan.floating, floating, {5000}, 0);
    plan.dt_stiffness = {1e5};
    plan.dt_particles = 600;
    plan.dt_steps = 150;
  } else {
    still.settle_time = 0.4;
    drop.periods = 2.5;
    add_runs(plan.still, still, {500, 1000, 2000}, 2);
    add_runs(plan.dam, dam, {1000, 2000}, 1);
    add_runs(plan.drop, drop, {500, 1000}, 1);
    // Longer: d = 0.02 and 0.016 m; the draft 2.5 and 3.1 d.
    floating.settle_time = 1.2;
    floating.end_time = 1.8;
    add_runs(plan.floating, floating, {5000, 10000}, 0);
    // Archimedes for the three primitives at d = 0.022 and 0.018 m (the quick run has none).
    for (const BodyShape shape : {BodyShape::box, BodyShape::sphere, BodyShape::capsule}) {
      SubmergedBodyConfig c;
      c.perturb_seed = o.perturb_seed;
      c.shape = shape;
      c.radius = shape == BodyShape::box ? 0.06 : shape == BodyShape::sphere ? 0.07 : 0.05;
      add_runs(plan.submerged, c, {5000, 10000}, 0);
    }
    plan.dt_stiffness = {1e2, 1e3, 1e4, 1e5, 1e6, 1e7};
    plan.dt_steps = 200;
  }
  // Overrides from the command line: the same configuration, other counts or policies.
  auto override = [&](auto& configs, const std::vector<int>& counts) {
    if (counts.empty() && o.policies.empty()) return;
    using Config = typename std::decay_t<decltype(configs)>::value_type;
    const Config base = configs.empty() ? Config{} : configs.front();
    std::vector<int> n = counts;
    if (n.empty())
      for (const auto& c : configs)
        if (std::find(n.begin(), n.end(), c.particles) == n.end()) n.push_back(c.particles);
    const std::vector<DtPolicy> pol = o.policies.empty() ? both : o.policies;
    configs.clear();
    for (int count : n)
      for (auto policy : pol) {
        Config c = base;
        c.particles = count, c.policy = policy;
        configs.push_back(c);
      }
  };
  override(plan.still, o.still_counts);
  override(plan.dam, o.dam_counts);
  override(plan.drop, o.drop_counts);
  if (!o.floating_counts.empty()) {
    const FloatingBoxConfig base = plan.floating.empty() ? floating : plan.floating.front();
    plan.floating.clear();
    add_runs(plan.floating, base, o.floating_counts, 0);
  }
  if (!o.still_water) plan.still.clear();
  if (!o.dam_break) plan.dam.clear();
  if (!o.droplet) plan.drop.clear();
  if (!o.submerged_counts.empty()) {
    // Each shape of the plan (or, in the quick run, the sphere) at the counts given.
    std::vector<SubmergedBodyConfig> shapes;
    for (const auto& c : plan.submerged)
      if (c.particles == plan.submerged.front().particles) shapes.push_back(c);
    if (shapes.empty()) shapes.push_back(SubmergedBodyConfig{});
    plan.submerged.clear();
    for (auto c : shapes) {
      c.perturb_seed = o.perturb_seed;
      add_runs(plan.submerged, c, o.submerged_counts, 0);
    }
  }
  if (!o.floating_box) plan.floating.clear();
  if (!o.submerged) plan.submerged.clear();
  // Every run once per solver, the solvers in the order asked for.
  auto per_solver = [&](auto& configs) {
    const auto base = configs;
    configs.clear();
    for (double solver : o.solvers)
      for (auto c : base) {
        c.solver = solver;
        configs.push_back(c);
      }
  };
  per_solver(plan.still);
  per_solver(plan.dam);
  per_solver(plan.drop);
  per_solver(plan.floating);
  per_solver(plan.submerged);
  // DFSPH's dam break has counts of its own: --dfsph-dam-particles, or in the full sweep (without
  // --dam-particles) 1k-32k, where the targets and the peer's figures are (issue 14).
  std::vector<int> dfsph_counts = o.dfsph_dam_counts;
  if (dfsph_counts.empty() && !o.quick && o.dam_counts.empty())
    dfsph_counts = {1000, 2000, 4000, 8000, 16000, 32000};
  const bool dfsph_asked = std::find(o.solvers.begin(), o.solvers.end(), 1.0) != o.solvers.end();
  if (!dfsph_counts.empty() && dfsph_asked && o.dam_break) {
    DamBreakConfig base = dam;
    base.solver = 1;
    std::vector<DamBreakConfig> kept, dfsph;
    for (const auto& c : plan.dam) (c.solver == 1 ? dfsph : kept).push_back(c);
    if (!dfsph.empty()) base = dfsph.front();
    for (std::size_t k = 0; k < dfsph_counts.size(); ++k) {
      DamBreakConfig c = base;
      c.particles = dfsph_counts[k];
      // The policies asked for, or adaptive at every count and fixed at the first.
      std::vector<DtPolicy> pol = o.policies;
      if (pol.empty()) pol = k == 0 ? both : std::vector<DtPolicy>{DtPolicy::adaptive};
      for (auto policy : pol) {
        c.policy = policy;
        kept.push_back(c);
      }
    }
    plan.dam = kept;
  }
  return plan;
}

std::vector<std::string> setup_lines(const Plan& plan) {
  std::vector<std::string> lines;
  std::ostringstream s;
  if (!plan.still.empty()) {
    const auto& c = plan.still.front();
    s << "still water: a column " << c.width << " m x " << c.height << " m x " << c.width
      << " m filling the floor of a box " << 1.5 * c.height
      << " m high; table defaults except sigma = 0; profile averaged over " << c.measure_time
      << " s after " << c.settle_time
      << " s of settling, in depth bins of about two particle layers; interior = bins at least h "
         "from the floor and the surface; bottom compression from a straight-line fit of the "
         "interior bins' density extrapolated to the floor.";
    lines.push_back(s.str());
    s.str("");
  }
  if (!plan.dam.empty()) {
    const auto& c = plan.dam.front();
    s << "dam break: a = " << c.a << " m, column a x 2a x " << c.depth << "a (full 3-D, walls at "
      << "front and back) in a tank " << c.tank_length << "a x " << c.tank_height << "a x "
      << c.depth << "a; k = " << c.stiffness << ", mu = " << c.viscosity
      << " Pa s (water), sigma = 0 (Weber ~2000), clamp p >= 0, restitution 0.3, box walls (no "
         "wall particles); front = largest x of a particle within 2d of the floor with two "
         "others within 2d behind it, plus d/2; H likewise at the back wall; run to T = "
      << c.end_T
      << ". Put back by the walls (here and in still water): the farthest the boundary stage "
         "moved a particle back inside the box over the run, in spacings d.";
    lines.push_back(s.str());
    s.str("");
  }
  if (!plan.drop.empty()) {
    const auto& c = plan.drop.front();
    s << "droplet: R = " << c.radius << " m, sigma = " << c.surface_tension
      << " N/m, mu = " << c.viscosity << " Pa s, k = " << c.stiffness << ", h = " << c.support_ratio
      << " d (support ratio; the solver's default is 2; dfsph: " << c.dfsph_support_ratio
      << ", its density solve diverged at 3), no gravity, box 6R; first " << c.relax_periods
      << " periods at rest with mu = " << c.relax_viscosity
      << " Pa s (the lattice ball's surface settles), then velocity A (-x, -y, 2z) (the l = 2 "
         "potential) with a deformation amplitude of "
      << c.amplitude << " R; run for " << c.periods
      << " theoretical periods; omega from a least-squares sinusoid fit of the quadrupole "
         "moment sum(2z^2 - x^2 - y^2)/sum(r^2). Also listed: the relaxed drop's mean pressure "
         "within R/2 of its centre over the Young-Laplace 2 sigma/R (laplace_pressure_ratio), and "
         "its kinetic energy over the mode's, after relaxing and as the mean over the run (well "
         "above 1: the drop boils), and the largest speed of its centre of mass over the run (its "
         "drift; the l = 2 start has none).";
    lines.push_back(s.str());
    s.str("");
  }
  if (!plan.floating.empty()) {
    const auto& c = plan.floating.front();
    s << "floating box: a dynamic box " << 2 * c.half_width << " m wide and " << 2 * c.half_height
      << " m high of " << c.density << " kg/m^3 (docs/design.md, \"Solid bodies\") released "
      << c.lift << " of its expected draft too high into still water " << c.depth
      << " m deep in a tank " << c.tank_width
      << " m square; table defaults except sigma = 0; draft = the still level the water's mass "
         "gives (its mass over rho0 and the box's submerged part) less the box's lowest corner, "
         "averaged from t = "
      << c.settle_time << " to " << c.end_time
      << " s (full sweep: 1.2-1.8 s); error = |draft / (rho_b / rho0 of its height) - 1|; "
         "gauge_draft_over_expected: the same with the water's level as a gauge at the walls "
         "reads it (the top particles' height plus d/2 over the columns within 4.5 d of the "
         "walls); pressure_zero_draft_over_expected: with the zero of the pressure fitted over "
         "those columns (wall_pressure_slope_over_rho0_g its slope); tilt_max_settled_deg: the "
         "box's largest tilt.";
    lines.push_back(s.str());
    s.str("");
  }
  if (!plan.submerged.empty()) {
    const auto& c = plan.submerged.front();
    s << "submerged_box, submerged_sphere, submerged_capsule: a fixed body (docs/design.md, "
         "\"Solid bodies\"), a cube of 0.12 m, a sphere of radius 0.07 m or a capsule of radius "
         "0.05 m with a segment of 0.12 m, its centre "
      << c.water_top - c.centre_y << " m under the surface of still water "
      << c.water_top + 0.5 * c.tank_height << " m deep in a tank " << c.tank_width
      << " m square; table defaults except sigma = 0; the fluid's vertical force on it averaged "
         "from t = "
      << c.settle_time << " to " << c.end_time
      << " s; error = |F / (rho0 g V) - 1| (Archimedes); sideways_force_max_over_weight: the "
         "largest horizontal force over the same time.";
    lines.push_back(s.str());
  }
  lines.push_back(
      "fixed dt = one constant step predicted before the run, with adaptive_time_step = 0: for "
      "mueller2003 the CFL prediction 0.25 h / sqrt(k); for dfsph its own CFL step 0.4 d / v at "
      "the case's speed scale v (dam break: Ritter's front speed 2 sqrt(2 g a); still water: "
      "sqrt(g H); droplet: the l = 2 start's largest surface speed), within the viscous and "
      "surface-tension limits at rest and sqrt(0.8 d / g). adaptive = the output interval as "
      "time_step, sub-stepped by the solver: mueller2003 by the library's stability limits "
      "(docs/design.md), dfsph by its CFL step 0.4 d / v_max on the largest speed and, in deep "
      "water, 0.45 d / sqrt(g H) (H the deepest water).");
  lines.push_back(
      "dam break, raw front RMS = the RMS of Z against the data as run; time shift dT = the shift "
      "of the run's T that fits the data best (dT > 0: the run leads), searched in [-1, 1], and "
      "the RMS after it; front speed = least-squares slope dZ/dT over the data's T range "
      "(0.41-3.33), beside the data's own.");
  return lines;
}

StabilityResult run_isolated(const SweepOptions& o, std::vector<std::string> args,
                             std::ostream& progress) {
  args.insert(args.begin(), o.self);
  const ChildOutcome child = run_child(args, o.case_timeout_s);
  StabilityResult r = from_key_values(child.output);
  if (!child.ok() || r.name.empty()) {
    r.crashed = true;
    r.failure = "process " + child.describe() + (r.failure.empty() ? "" : "; " + r.failure);
    progress << "  " << args[2] << ": " << r.failure << "\n" << std::flush;
  }
  return r;
}

// `saved` runs after every case, so that an interrupted sweep leaves what it measured.
void run_validation(const SweepOptions& o, const Plan& plan, Report& report, std::ostream& progress,
                    const std::function<void()>& saved) {
  // <case>_<solver>_<particles>[_fixed].csv
  auto series_file = [](const char* name, const auto& c) {
    return std::string(name) + "_" + solver_name(c.solver) + "_" + std::to_string(c.particles) +
           (c.policy == DtPolicy::fixed ? "_fixed" : "") + ".csv";
  };
  auto announce = [&](const char* name, const auto& c) {
    progress << name << ", " << solver_name(c.solver) << ", " << c.particles << " particles, "
             << to_string(c.policy) << "\n";
  };
  for (const auto& c : plan.still) {
    announce("still water", c);
    report.cases.push_back(run_still_water(c, progress));
    saved();
  }
  for (auto c : plan.dam) {
    const std::string file = series_file("dambreak", c);
    c.reference_csv = o.reference_csv;
    c.series_csv = (std::filesystem::path(o.out_dir) / file).string();
    announce("dam break", c);
    report.cases.push_back(run_dam_break(c, progress));
    report.dam_break_runs.push_back({solver_name(c.solver), c.particles, c.policy, file});
    saved();
  }
  for (auto c : plan.drop) {
    const std::string file = series_file("droplet", c);
    c.series_csv = (std::filesystem::path(o.out_dir) / file).string();
    announce("droplet", c);
    report.cases.push_back(run_droplet(c, progress));
    report.droplet_runs.push_back({solver_name(c.solver), c.particles, c.policy, file});
    saved();
  }
  for (const auto& c : plan.floating) {
    announce("floating box", c);
    report.cases.push_back(run_floating_box(c, progress));
    saved();
  }
  for (const auto& c : plan.submerged) {
    announce(submerged_case_name(c.shape), c);
    report.cases.push_back(run_submerged_body(c, progress));
    saved();
  }
}

}  // namespace

Report run_report(const SweepOptions& o, std::ostream& progress) {
  const auto start = std::chrono::steady_clock::now();
  const Plan plan = make_plan(o);
  Report report;
  report.command = o.command;
  report.quick = o.quick;
  report.started_utc = o.started_utc;
  report.load_start = load_average();
  report.notes = o.notes;
  if (o.wall_slip != Parameters{}.wall_slip)
    report.notes.push_back("wall_slip = " + std::to_string(o.wall_slip) +
                           " in the still water and the dam break (--wall-slip)");
  if (o.droplet_sigma != DropletConfig{}.surface_tension)
    report.notes.push_back("the droplet's surface tension " + std::to_string(o.droplet_sigma) +
                           " N/m (--droplet-sigma)");
  const std::filesystem::path out(o.out_dir);
  // The Markdown report is rewritten after every part (and every validation run), so an
  // interrupted run still leaves a readable report of what it measured.
  auto save_markdown = [&] {
    report.load_end = load_average();
    report.total_wall_s =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    write_markdown((out / "report.md").string(), report);
  };

  if (o.validation) {
    report.setup = setup_lines(plan);
    run_validation(o, plan, report, progress, [&] {
      write_results_csv((out / "results.csv").string(), report.cases);
      save_markdown();
    });
  }
  if (o.stability) {
    progress << "stability suite\n";
    for (const auto& c : stability_cases(o.quick)) {
      std::vector<std::string> args{"--stability-case", c.name};
      if (o.quick) args.push_back("--quick");
      StabilityResult r = run_isolated(o, args, progress);
      r.name = c.name;
      r.settings = c.settings;
      r.must_be_stable = c.must_be_stable;
      report.stability.push_back(r);
    }
    write_stability_csv((out / "stability.csv").string(), report.stability);
    save_markdown();
  }
  if (o.dt_study) {
    progress << "largest stable fixed dt against stiffness\n";
    report.dt_probe_particles = plan.dt_particles;
    report.dt_probe_steps = plan.dt_steps;
    const ProbeRunner runner = [&](const FixedStepProbe& p) {
      std::ostringstream k, dt;
      k.precision(17);
      dt.precision(17);
      k << p.stiffness;
      dt << p.dt;
      return run_isolated(o,
                          {"--stability-case", "fixed_step_probe", "--probe-k", k.str(),
                           "--probe-dt", dt.str(), "--probe-particles", std::to_string(p.particles),
                           "--probe-steps", std::to_string(p.steps)},
                          progress);
    };
    for (double k : plan.dt_stiffness)
      report.dt_limits.push_back(
          find_largest_stable_dt(k, plan.dt_particles, plan.dt_steps, runner, progress));
    write_dt_limits_csv((out / "dt_limits.csv").string(), report.dt_limits);
    save_markdown();
  }
  if (o.scenes) {
    progress << "what each scene leaves out (" << o.scene_dir << ")\n";
    report.stages = measure_scene_stages(o.scene_dir, o.quick, progress);
    write_stages_csv((out / "stages.csv").string(), report.stages);
  }
  report.plots = make_plots(o.out_dir, o.reference_csv, report);
  report.threshold_failures = check_thresholds(report, o.quick);
  save_markdown();
  return report;
}

}  // namespace sph::report
