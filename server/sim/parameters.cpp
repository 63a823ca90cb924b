#include "sph/parameters.h"

#include <array>
#include <cmath>
#include <sstream>

namespace sph {
namespace {

constexpr Parameters kDefaults{};

using K = ParamKind;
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
                  1.0, 1e7, kDefaults.stiffness, false, &Parameters::stiffness},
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
                  &Parameters::clamp_negative_pressure},
    ParameterInfo{"support_ratio", "", "support radius h over particle spacing (restart)", K::real,
                  1.2, 4.0, kDefaults.support_ratio, true, &Parameters::support_ratio},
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
  }
  return "real";
}

}  // namespace sph
