#include "server_parameters.h"

#include <array>

namespace sph::server {
namespace {

constexpr ServerParameters kDefaults{};

using K = ParamKind;
const std::array kTable{
    ServerParameterInfo{{"mesh_spacing", "h", "surface mesh grid spacing in units of h", K::real,
                         0.1, 2.0, kDefaults.mesh_spacing, false},
                        &ServerParameters::mesh_spacing},
    ServerParameterInfo{{"mesh_rate", "Hz", "surface mesh frames per second", K::real, 0.1, 120.0,
                         kDefaults.mesh_rate, false},
                        &ServerParameters::mesh_rate},
};

}  // namespace

std::span<const ServerParameterInfo> server_parameter_table() {
  return kTable;
}

const ServerParameterInfo* find_server_parameter(std::string_view name) {
  return find_entry(server_parameter_table(), name);
}

std::string all_parameter_names() {
  return "simulation: " + parameter_names() + "; server: " + entry_names(server_parameter_table());
}

std::optional<std::string> check_any_parameter(std::string_view name, double value) {
  if (const ParameterInfo* info = find_parameter(name)) {
    if (auto err = check_parameter(*info, value)) return *err + " (a simulation parameter)";
    return std::nullopt;
  }
  if (const ServerParameterInfo* info = find_server_parameter(name)) {
    if (auto err = check_parameter(*info, value)) return *err + " (a server parameter)";
    return std::nullopt;
  }
  return "unknown parameter '" + std::string(name) + "' (known: " + all_parameter_names() + ")";
}

std::optional<std::string> apply_values(const std::map<std::string, double>& values,
                                        Parameters& sim, ServerParameters& server) {
  if (values.empty()) return std::string("no parameter values given");
  Parameters next_sim = sim;
  ServerParameters next_server = server;
  for (const auto& [name, value] : values) {
    if (auto err = check_any_parameter(name, value)) return err;
    if (const ParameterInfo* info = find_parameter(name))
      next_sim.*info->field = value;
    else
      next_server.*find_server_parameter(name)->field = value;
  }
  sim = next_sim;
  server = next_server;
  return std::nullopt;
}

}  // namespace sph::server
