// The figures, drawn by gnuplot (Debian package gnuplot-nox) from small data files it writes next
// to them; the script stays in the output directory so the figures can be redrawn by hand.
#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "child_outcome.h"
#include "report_writer.h"

namespace sph::report {

namespace {

std::string find_in_path(const std::string& program) {
  const char* path = std::getenv("PATH");
  std::istringstream dirs(path ? path : "/usr/bin:/bin");
  std::string dir;
  while (std::getline(dirs, dir, ':')) {
    const std::filesystem::path candidate = std::filesystem::path(dir) / program;
    if (std::filesystem::exists(candidate)) return candidate.string();
  }
  return "";
}

// One gnuplot curve per run: column `column` of its series CSV against column 1; `lead` goes before
// the first (", " when the plot command already names a curve). Solid: adaptive; dashed: fixed.
void series_curves(std::ostream& gp, const std::vector<SeriesRun>& runs, int column,
                   std::string lead) {
  for (const auto& run : runs) {
    gp << lead << "'" << run.series_file << "' skip 1 u 1:" << column << " w l lw 2 "
       << (run.policy == DtPolicy::fixed ? "dt 2 " : "") << "t '" << run.solver << " "
       << run.particles << " " << to_string(run.policy) << "'";
    lead = ", ";
  }
}

// wall error particles of one case, solver and policy.
std::string write_case_data(const std::filesystem::path& dir, const std::vector<CaseResult>& cases,
                            const std::string& name, const std::string& solver, DtPolicy policy) {
  const std::string file = "plotdata_" + name + "_" + solver + "_" + to_string(policy) + ".dat";
  std::ofstream out(dir / file);
  out << "# wall_s error particles\n";
  for (const auto& c : cases)
    if (c.case_name == name && c.solver == solver && c.policy == policy && c.ok &&
        std::isfinite(c.error))
      out << c.health.wall_s << ' ' << c.error << ' ' << c.particles << '\n';
  return file;
}

void error_panel(std::ostream& gp, const std::filesystem::path& dir, const Report& r,
                 const std::string& name, const std::string& title, const std::string& ylabel) {
  struct Style {
    const char* solver;
    DtPolicy policy;
    const char* look;
    const char* title;
  };
  const Style styles[] = {
      {"mueller2003", DtPolicy::adaptive, "pt 7 lc rgb '#1f77b4'", "mueller2003, adaptive dt"},
      {"mueller2003", DtPolicy::fixed, "pt 5 lc rgb '#d62728'", "mueller2003, fixed dt"},
      {"dfsph", DtPolicy::adaptive, "pt 9 lc rgb '#ff7f0e'", "dfsph, adaptive (CFL) dt"},
      {"dfsph", DtPolicy::fixed, "pt 11 lc rgb '#8c564b'", "dfsph, fixed dt"},
  };
  gp << "set title '" << title << "'\nset ylabel '" << ylabel << "'\nplot ";
  std::string lead;
  for (const Style& st : styles) {
    const bool any = std::any_of(r.cases.begin(), r.cases.end(), [&](const CaseResult& c) {
      return c.case_name == name && c.solver == st.solver && c.policy == st.policy && c.ok &&
             std::isfinite(c.error);
    });
    if (!any) continue;
    const std::string f = write_case_data(dir, r.cases, name, st.solver, st.policy);
    gp << lead << "'" << f << "' u 1:2 w lp " << st.look << " t '" << st.title << "', '" << f
       << "' u 1:2:3 w labels offset 0,1 font ',8' notitle";
    lead = ", ";
  }
  if (name == "dam_break") {
    // Quoted, not measured here, for a widely used C++ SPH library on this machine and dam break
    // (2 threads). Its DFSPH (issue 14): raw front RMS 0.093 at 16k particles in 11.9 s; at 65k
    // it took 85 s (front RMS about 0.10, issue 6). Its weakly compressible solver (issue 6):
    // 0.24-0.34 in 0.5-48 s (the two ends drawn).
    gp << lead
       << "'-' u 1:2 w p pt 6 ps 1.5 lc rgb '#2ca02c' t 'peer DFSPH 16k, 65k (quoted in issues "
          "14, 6; not measured here)', '-' u 1:2 w p pt 4 ps 1.5 lc rgb '#9467bd' t 'peer WCSPH "
          "range (quoted in issue 6)'\n11.9 0.093\n85 0.10\ne\n0.5 0.34\n48 0.24\ne\n";
  } else if (lead.empty()) {
    gp << "NaN notitle\n";  // nothing measured for this case
  } else {
    gp << "\n";
  }
}

}  // namespace

std::vector<std::string> make_plots(const std::string& dir_name, const std::string& reference_csv,
                                    Report& report) {
  const std::filesystem::path dir(dir_name);
  const std::string gnuplot = find_in_path("gnuplot");
  std::ofstream gp(dir / "plots.gp");
  gp << "# Written by sph-report; run `gnuplot plots.gp` in this directory to redraw.\n"
        "set terminal pngcairo noenhanced size 1500,480 font ',10'\nset grid\nset key top right "
        "font ',8'\n"
        "set output 'error_vs_wall.png'\nset multiplot layout 1,3\n"
        "set logscale xy\nset xlabel 'wall time (s)'\n";
  error_panel(gp, dir, report, "dam_break", "dam break: front vs Martin & Moyce", "RMS of Z = x/a");
  error_panel(gp, dir, report, "still_water", "still water: hydrostatic pressure",
              "RMS(p - rho0 g (H-y)) / (rho0 g H)");
  error_panel(gp, dir, report, "droplet", "droplet: l = 2 frequency", "|omega/omega_th - 1|");
  gp << "unset multiplot\nunset logscale\n";
  std::vector<std::string> made{"error_vs_wall.png"};

  if (!report.dam_break_runs.empty()) {
    // The measurements next to the figure, so that plots.gp redraws it from this directory.
    const Reference ref = read_reference_csv(reference_csv);
    std::ofstream data(dir / "plotdata_martin_moyce.dat");
    data << "# T,Z of Martin & Moyce (1952), from " << reference_csv << "\n";
    for (std::size_t i = 0; i < ref.t.size(); ++i) data << ref.t[i] << ',' << ref.z[i] << '\n';
    gp << "set terminal pngcairo noenhanced size 900,560 font ',10'\nset output "
          "'dambreak_front.png'\n"
          "set title 'dam break front Z(T), T = t sqrt(2g/a)'\nset xlabel 'T'\n"
          "set ylabel 'Z = x / a'\nset key top left\nset xrange [0:8]\n"
          "set datafile separator ','\n"
          "plot 'plotdata_martin_moyce.dat' u 1:2 w p pt 7 ps 1.3 lc rgb 'black' "
          "t 'Martin & Moyce 1952'";
    series_curves(gp, report.dam_break_runs, 2, ", ");
    gp << "\nunset xrange\nset datafile separator whitespace\n";
    made.push_back("dambreak_front.png");
  }
  if (!report.droplet_runs.empty()) {
    // The shape signal the frequency is fitted to, and the kinetic energy against the mode's:
    // a drop that boils shows it here at a glance.
    gp << "set terminal pngcairo noenhanced size 1200,480 font ',10'\nset output "
          "'droplet_shape.png'\nset multiplot layout 1,2\nset datafile separator ','\n"
          "set key top right font ',8'\nset xlabel 't / T_theory'\n"
          "set title 'droplet: quadrupole q(t) (a clean l = 2 mode is a sinusoid of period 1)'\n"
          "set ylabel 'q = sum(2z^2 - x^2 - y^2) / sum(r^2)'\nplot ";
    series_curves(gp, report.droplet_runs, 2, "");
    gp << "\nset title 'droplet: kinetic energy / the l = 2 mode''s'\nset logscale y\n"
          "set ylabel 'E_kin / E_mode'\nplot ";
    series_curves(gp, report.droplet_runs, 3, "");
    gp << "\nunset logscale\nunset multiplot\nset datafile separator whitespace\n";
    made.push_back("droplet_shape.png");
  }
  if (!report.dt_limits.empty()) {
    std::ofstream data(dir / "plotdata_dt_limits.dat");
    data << "# k cfl_dt largest_stable\n";
    for (const auto& d : report.dt_limits)
      data << d.stiffness << ' ' << d.cfl_dt << ' ' << d.largest_stable << '\n';
    gp << "set terminal pngcairo noenhanced size 700,500 font ',10'\nset output 'dt_limits.png'\n"
          "set title 'largest stable fixed dt'\nset logscale xy\nset xlabel 'k (m^2/s^2)'\n"
          "set ylabel 'dt (s)'\nset key top right\n"
          "plot 'plotdata_dt_limits.dat' u 1:3 w lp pt 7 t 'largest stable (measured)', "
          "'plotdata_dt_limits.dat' u 1:2 w l dt 2 t 'CFL 0.25 h / sqrt(k)'\n";
    made.push_back("dt_limits.png");
  }
  gp.close();

  if (gnuplot.empty()) {
    report.notes.push_back(
        "gnuplot was not found (Debian package gnuplot-nox): no PNG figures; "
        "the CSV tables and plots.gp were still written.");
    return {};
  }
  const ChildOutcome run = run_child(
      {"/bin/sh", "-c", "cd '" + dir.string() + "' && '" + gnuplot + "' plots.gp 2>&1"}, 120);
  if (!run.ok()) {
    report.notes.push_back("gnuplot failed (" + run.describe() + "): " + run.output);
    return {};
  }
  return made;
}

}  // namespace sph::report
