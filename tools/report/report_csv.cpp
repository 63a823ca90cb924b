// The CSV tables of the report: one row per run, machine-readable, full precision.
#include <fstream>
#include <stdexcept>

#include "report_writer.h"

namespace sph::report {

namespace {

std::ofstream open_csv(const std::string& path) {
  std::ofstream out(path);
  if (!out) throw std::runtime_error("cannot write " + path);
  out.precision(6);
  return out;
}

}  // namespace

void write_results_csv(const std::string& path, const std::vector<CaseResult>& cases) {
  auto out = open_csv(path);
  out << "case,solver,particles,requested_particles,dt_policy,fixed_dt_s,mean_dt_s,min_dt_s,sim_"
         "time_s,"
         "wall_s,cpu_s,error_name,error,ok,non_finite,max_outside,max_density_error,guard_events,"
         "measures,note\n";
  for (const auto& c : cases) {
    const Health& h = c.health;
    out << c.case_name << ',' << c.solver << ',' << c.particles << ',' << c.requested_particles
        << ',' << to_string(c.policy) << ',' << c.fixed_dt << ',' << h.mean_dt() << ',' << h.min_dt
        << ',' << h.sim_time << ',' << h.wall_s << ',' << h.cpu_s << ",\"" << c.error_name << "\","
        << c.error << ',' << c.ok << ',' << h.non_finite << ',' << h.max_outside << ','
        << h.max_density_error << ',' << h.guard_events << ",\"";
    for (std::size_t i = 0; i < c.measures.size(); ++i)
      out << (i ? ";" : "") << c.measures[i].first << '=' << c.measures[i].second;
    out << "\",\"" << c.note << "\"\n";
  }
}

void write_stability_csv(const std::string& path, const std::vector<StabilityResult>& rows) {
  auto out = open_csv(path);
  out << "case,settings,must_be_stable,stable,particles,steps,substeps,sim_time_s,wall_s,cpu_s,"
         "min_dt_s,mean_dt_s,max_dt_s,non_finite,max_outside,max_outside_reported,"
         "max_density_error,late_density_error,density_bound,guard_events,max_speed,crashed,"
         "failure,solver,wall_put_back_max_d,wall_margin_d,escaped_before_clamp,solves,"
         "iteration_cap_hits,solver_density_error_max,solver_divergence_error_max\n";
  for (const auto& r : rows) {
    const Health& h = r.health;
    out << r.name << ",\"" << r.settings << "\"," << r.must_be_stable << ',' << r.stable() << ','
        << r.particles << ',' << h.steps << ',' << h.substeps << ',' << h.sim_time << ','
        << h.wall_s << ',' << h.cpu_s << ',' << h.min_dt << ',' << h.mean_dt() << ',' << h.max_dt
        << ',' << h.non_finite << ',' << h.max_outside << ',' << h.max_outside_reported << ','
        << h.max_density_error << ',' << h.late_density_error << ',' << r.density_bound << ','
        << h.guard_events << ',' << h.max_speed << ',' << r.crashed << ",\"" << r.failure << "\","
        << choice_name("solver", double(r.solver)) << ','
        << (r.spacing > 0 ? h.max_wall_penetration / r.spacing : 0.0) << ','
        << (r.spacing > 0 ? r.wall_margin / r.spacing : 0.0) << ',' << r.escaped_before_clamp()
        << ',' << r.solves << ',' << r.cap_hits << ',' << r.max_solver_density_error << ','
        << r.max_solver_divergence_error << "\n";
  }
}

void write_dt_limits_csv(const std::string& path, const std::vector<DtLimitRow>& rows) {
  auto out = open_csv(path);
  out << "stiffness,h_m,cfl_dt_s,largest_stable_dt_s,smallest_unstable_dt_s,ratio_to_cfl,probes\n";
  for (const auto& r : rows)
    out << r.stiffness << ',' << r.support << ',' << r.cfl_dt << ',' << r.largest_stable << ','
        << r.smallest_unstable << ',' << r.largest_stable / r.cfl_dt << ',' << r.probes << '\n';
}

void write_stages_csv(const std::string& path, const std::vector<StageTiming>& rows) {
  auto out = open_csv(path);
  out << "scene,variant,particles,steps,sigma,mu,rotation,ms_per_step,substeps_per_step,"
         "ms_per_substep,mesh_build_ms,surface_accel_rms,viscous_accel_rms";
  for (int k = 0; k < kStageCount; ++k) {
    const std::string name(to_string(static_cast<Stage>(k)));
    out << ',' << name << "_ran," << name << "_ms_per_step";
  }
  out << '\n';
  for (const auto& r : rows) {
    out << r.scene << ',' << r.variant << ',' << r.particles << ',' << r.steps << ',' << r.sigma
        << ',' << r.mu << ',' << r.rotation << ',' << r.ms_per_step << ',' << r.substeps_per_step
        << ',' << r.ms_per_substep << ',' << r.mesh_ms << ',' << r.surface_accel_rms << ','
        << r.viscous_accel_rms;
    for (int k = 0; k < kStageCount; ++k) out << ',' << r.ran[k] << ',' << r.stage_ms_per_step[k];
    out << '\n';
  }
}

}  // namespace sph::report
