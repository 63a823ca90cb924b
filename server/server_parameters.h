// The server's parameter table: values only the server reads (the surface mesh it builds for
// viewers), in the simulation table's entry type (sph/parameters.h) so that both are checked,
// listed and set alike. The wire State lists the simulation's table then this one; `set`, --set
// and scene files accept names of either (docs/design.md, "Parameters").
#pragma once

#include <map>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "sph/parameters.h"

namespace sph::server {

struct ServerParameters {
  double mesh_spacing = 0.5;  // surface mesh grid spacing, in units of h
  double mesh_rate = 15.0;    // surface mesh frames per second (wall time)
};

using ServerParameterInfo = ParameterEntry<ServerParameters>;

std::span<const ServerParameterInfo> server_parameter_table();
// nullptr when the server's table has no parameter of that name.
const ServerParameterInfo* find_server_parameter(std::string_view name);

// "simulation: a, b, ...; server: c, d": the names of both tables, for "unknown parameter"
// messages.
std::string all_parameter_names();

// Checks `value` for the parameter `name` of either table: the error names the parameter, the
// table it belongs to when the value is bad, and both tables' names when it is unknown.
std::optional<std::string> check_any_parameter(std::string_view name, double value);

// Applies a partial set of values of both tables, all or nothing: on the first unknown name,
// non-finite or out-of-range value (in name order) it returns the error and changes nothing.
std::optional<std::string> apply_values(const std::map<std::string, double>& values,
                                        Parameters& sim, ServerParameters& server);

// Reads "name=value" items as a user writes them on a command line (--set): the value a number
// or, for a choice, one of its names ("solver=dfsph"). Returns the error naming the bad item, or
// fills values.
std::optional<std::string> parse_assignments(const std::vector<std::string>& items,
                                             std::map<std::string, double>& values);

}  // namespace sph::server
