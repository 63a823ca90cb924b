#include "solver_hud.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <optional>

namespace sph::viewer {
namespace {

std::optional<double> known_value(const SliderModel& model, const char* parameter) {
  const auto i = model.index_of(parameter);
  if (!i || !model.slider(*i).known) return std::nullopt;
  return model.slider(*i).value;
}

template <typename... Args>
std::string format(const char* fmt, Args... args) {
  char buf[160];
  std::snprintf(buf, sizeof buf, fmt, args...);
  return buf;
}

// "0.018 % (tolerance 0.02 %)": an error reached, as a percentage of rho0, against its tolerance.
std::string against(double error, std::optional<double> tolerance) {
  std::string out = format("%.3g %%", 100 * error);
  if (tolerance) out += format(" (tolerance %.3g %%)", 100 * *tolerance);
  return out;
}

}  // namespace

std::vector<HudLine> solver_hud_lines(const sph::v1::StepStats& st, const SliderModel& model) {
  std::vector<HudLine> lines;
  if (st.solver().empty()) return lines;
  if (st.solver() == "dfsph") {
    lines.push_back({"Solver       dfsph (divergence-free)"});
    const unsigned substeps = std::max(1u, st.substeps());
    lines.push_back(
        {format("Iterations   density %u, divergence %u per step (%.1f, %.1f per sub-step)",
                st.density_iterations(), st.divergence_iterations(),
                double(st.density_iterations()) / substeps,
                double(st.divergence_iterations()) / substeps)});
    lines.push_back(
        {"Solve error  density " +
         against(st.solver_density_error(), known_value(model, "dfsph_density_tolerance")) +
         ", divergence " +
         against(st.solver_divergence_error(), known_value(model, "dfsph_divergence_tolerance"))});
    // Two solves a sub-step: the divergence-free one and the constant-density one.
    std::string caps =
        format("Cap hits     %u of %u solves this step", st.iteration_cap_hits(), 2 * substeps);
    if (auto cap = known_value(model, "dfsph_max_iterations"))
      caps += format(" (cap %.0f iterations)", *cap);
    lines.push_back({caps, st.iteration_cap_hits() > 0});
    return lines;
  }
  if (st.solver() == "mueller2003") {
    std::string text = "Solver       mueller2003 (weakly compressible)";
    if (auto k = known_value(model, "stiffness"); k && *k >= 0)
      text += format(", k %.4g m^2/s^2, sound speed %.3g m/s", *k, std::sqrt(*k));
    lines.push_back({text});
    return lines;
  }
  lines.push_back({"Solver       " + st.solver()});
  return lines;
}

std::optional<HudLine> body_hud_line(const sph::v1::StepStats& st, int bodies) {
  if (bodies <= 0) return std::nullopt;
  std::string text = format("Bodies       %d, fluid inside %u", bodies, st.fluid_inside_bodies());
  if (st.body_corrections() > 0)
    text += format(", %u put back this step (deepest %.2g mm)", st.body_corrections(),
                   1000 * st.body_penetration_max());
  return HudLine{text, st.fluid_inside_bodies() > 0};
}

}  // namespace sph::viewer
