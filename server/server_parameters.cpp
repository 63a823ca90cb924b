#include "server_parameters.h"

#include <array>
#include <exception>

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

std::optional<std::string> parse_assignments(const std::vector<std::string>& items,
                                             std::map<std::string, double>& values) {
  for (const std::string& item : items) {
    const std::size_t eq = item.find('=');
    if (eq == std::string::npos || eq == 0) return item + ": expected name=value";
    const std::string name = item.substr(0, eq), text = item.substr(eq + 1);
    double value = 0;
    if (find_parameter(name)) {
      if (auto err = parse_parameter(name, text, value)) return *err;
    } else {
      std::size_t used = 0;
      try {
        value = std::stod(text, &used);
      } catch (const std::exception&) {
        used = 0;
      }
      if (used == 0 || used != text.size()) {
        if (!find_server_parameter(name))
          return "unknown parameter '" + name + "' (known: " + all_parameter_names() + ")";
        return item + ": '" + text + "' is not a number";
      }
    }
    values[name] = value;
  }
  return std::nullopt;
}

}  // namespace sph::server
