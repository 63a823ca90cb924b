#include "sph/parameters.h"

#include <array>
#include <cmath>
#include <sstream>
#include <stdexcept>
#include <string>

namespace sph {
namespace {

constexpr Parameters kDefaults{};

using K = ParamKind;
constexpr std::array<std::string_view, 2> kSolverNames{"mueller2003", "dfsph"};
// The parameters one solver alone reads: Müller's pressure p = k (rho - rho0) and its clamp
// (density_stage.cpp), DFSPH's tolerances and cap (dfsph_solver.h). Every other parameter acts in
// both.
constexpr std::array<std::string_view, 1> kMuellerOnly{kSolverNames[0]};
constexpr std::array<std::string_view, 1> kDfsphOnly{kSolverNames[1]};

// Ranges are what the solver is tested to stay stable over (see the stability suite), not the
// physically possible: the stability limits keep every value here safe, only slower.
const std::array kTable{
    ParameterInfo{"particle_count", "", "number of particles (takes effect on restart)", K::integer,
                  1, 1'000'000, kDefaults.particle_count, true, &Parameters::particle_count},
    ParameterInfo{"time_step", "s", "largest time step; the stability limits may sub-step it",
                  K::real, 1e-5, 0.02, kDefaults.time_step, false, &Parameters::time_step},
    ParameterInfo{"rotation_speed", "rad/s", "box rotation speed, counter-clockwise positive",
                  K::real, -6.0, 6.0, kDefaults.rotation_speed, false, &Parameters::rotation_speed},
    ParameterInfo{"viscosity", "Pa s", "dynamic viscosity mu", K::real, 0.0, 50.0,
                  kDefaults.viscosity, false, &Parameters::viscosity},
    ParameterInfo{"stiffness", "m^2/s^2", "k in p = k (rho - rho0); sound speed sqrt(k)", K::real,
                  1.0, 1e7, kDefaults.stiffness, false, &Parameters::stiffness, kMuellerOnly},
    ParameterInfo{"rest_density", "kg/m^3", "rest density rho0 (takes effect on restart)", K::real,
                  1.0, 20000.0, kDefaults.rest_density, true, &Parameters::rest_density},
    ParameterInfo{"surface_tension", "N/m", "surface tension sigma (0 turns it off)", K::real, 0.0,
                  10.0, kDefaults.surface_tension, false, &Parameters::surface_tension},
    ParameterInfo{"surface_threshold", "1/m", "colour-field gradient below which no surface force",
                  K::real, 0.0, 1000.0, kDefaults.surface_threshold, false,
                  &Parameters::surface_threshold},
    ParameterInfo{"gravity", "m/s^2", "gravity along -y", K::real, -500.0, 500.0, kDefaults.gravity,
                  false, &Parameters::gravity},
    ParameterInfo{"restitution", "", "fraction of the normal velocity kept at a wall", K::real, 0.0,
                  1.0, kDefaults.restitution, false, &Parameters::restitution},
    ParameterInfo{"adaptive_time_step", "", "1: sub-step to obey the stability limits", K::boolean,
                  0, 1, kDefaults.adaptive_time_step, false, &Parameters::adaptive_time_step},
    ParameterInfo{"clamp_negative_pressure", "", "1: clamp p >= 0 at the free surface", K::boolean,
                  0, 1, kDefaults.clamp_negative_pressure, false,
                  &Parameters::clamp_negative_pressure, kMuellerOnly},
    ParameterInfo{"support_ratio", "", "support radius h over particle spacing (restart)", K::real,
                  1.2, 4.0, kDefaults.support_ratio, true, &Parameters::support_ratio},
    ParameterInfo{"solver", "",
                  "pressure solver: mueller2003 (weakly compressible, stiffness) or dfsph "
                  "(divergence-free, incompressible)",
                  K::choice, 0, double(kSolverNames.size() - 1), kDefaults.solver, false,
                  &Parameters::solver},
    ParameterInfo{"dfsph_density_tolerance", "",
                  "DFSPH: mean density error (rho - rho0)/rho0 the constant-density solve reaches",
                  K::real, 1e-5, 0.1, kDefaults.dfsph_density_tolerance, false,
                  &Parameters::dfsph_density_tolerance, kDfsphOnly},
    ParameterInfo{"dfsph_divergence_tolerance", "",
                  "DFSPH: mean density change per step, (D rho/Dt) dt/rho0, the divergence-free "
                  "solve reaches",
                  K::real, 1e-5, 0.5, kDefaults.dfsph_divergence_tolerance, false,
                  &Parameters::dfsph_divergence_tolerance, kDfsphOnly},
    ParameterInfo{"dfsph_max_iterations", "", "DFSPH: most corrections per solve", K::integer, 1,
                  1000, kDefaults.dfsph_max_iterations, false, &Parameters::dfsph_max_iterations,
                  kDfsphOnly},
    ParameterInfo{"wall_slip", "",
                  "tangential wall velocity kept by the wall ghosts: 1 free slip, 0 no slip",
                  K::real, 0.0, 1.0, kDefaults.wall_slip, false, &Parameters::wall_slip},
};

}  // namespace

std::span<const ParameterInfo> parameter_table() {
  return kTable;
}

const ParameterInfo* find_parameter(std::string_view name) {
  return find_entry(parameter_table(), name);
}

std::optional<std::string> check_parameter(const ParameterSpec& info, double value) {
  std::ostringstream msg;
  msg << info.name << " = " << value << ": ";
  if (!std::isfinite(value)) {
    msg << "not a finite number";
    return msg.str();
  }
  if (info.kind == K::boolean && value != 0.0 && value != 1.0) {
    msg << "must be 0 or 1";
    return msg.str();
  }
  if (const auto names = parameter_choices(info.name);
      info.kind == K::choice &&
      (value != std::floor(value) || value < 0 || value >= double(names.size()))) {
    msg << "must be one of ";
    for (std::size_t i = 0; i < names.size(); ++i)
      msg << (i ? ", " : "") << names[i] << " (" << i << ")";
    return msg.str();
  }
  if (info.kind == K::integer && value != std::floor(value)) {
    msg << "must be a whole number";
    return msg.str();
  }
  if (value < info.min || value > info.max) {
    msg << "out of range [" << info.min << ", " << info.max << "]";
    if (!info.unit.empty()) msg << " " << info.unit;
    return msg.str();
  }
  return std::nullopt;
}

std::optional<std::string> check_parameter(std::string_view name, double value) {
  const ParameterInfo* info = find_parameter(name);
  if (!info)
    return "unknown parameter '" + std::string(name) + "' (known: " + parameter_names() + ")";
  return check_parameter(*info, value);
}

std::span<const std::string_view> parameter_choices(std::string_view name) {
  if (name == "solver") return kSolverNames;
  return {};
}

std::string_view choice_name(std::string_view parameter, double value) {
  const auto names = parameter_choices(parameter);
  if (value != std::floor(value) || value < 0 || value >= double(names.size())) return {};
  return names[std::size_t(value)];
}

std::optional<std::string> parse_parameter(std::string_view name, std::string_view text,
                                           double& value) {
  const ParameterInfo* info = find_parameter(name);
  if (!info)
    return "unknown parameter '" + std::string(name) + "' (known: " + parameter_names() + ")";
  const auto names = parameter_choices(name);
  for (std::size_t i = 0; i < names.size(); ++i)
    if (names[i] == text) {
      value = double(i);
      return std::nullopt;
    }
  const std::string s(text);
  std::size_t used = 0;
  double v = 0;
  try {
    v = std::stod(s, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used == 0 || used != s.size()) {
    std::string msg = std::string(name) + " = '" + s + "': ";
    if (info->kind == K::choice) {
      msg += "must be one of ";
      for (std::size_t i = 0; i < names.size(); ++i) msg += (i ? ", " : "") + std::string(names[i]);
    } else {
      msg += "not a number";
    }
    return msg;
  }
  if (auto err = check_parameter(*info, v)) return err;
  value = v;
  return std::nullopt;
}

std::string parameter_names() {
  return entry_names(parameter_table());
}

std::string_view to_string(ParamKind kind) {
  switch (kind) {
    case K::real:
      return "real";
    case K::integer:
      return "integer";
    case K::boolean:
      return "bool";
    case K::choice:
      return "choice";
  }
  return "real";
}

}  // namespace sph
