// The simulation's parameter table: every physical or numerical value the solver reads, with its
// unit, default and allowed range, in one place. The names here are the names used everywhere
// (scene files, the wire, sphctl). Values only the server reads (the surface mesh's spacing and
// rate) are in the server's own table of the same entry type (server/server_parameters.h); the
// wire State lists both (docs/design.md, "Parameters").
#pragma once

#include <cstddef>
#include <optional>
#include <span>
#include <string>
#include <string_view>

namespace sph {

enum class ParamKind { real, integer, boolean, choice };

// The pressure solvers (parameter `solver`, a choice: the value is the index, names on the wire).
enum class Solver : int {
  mueller2003 = 0,  // weakly compressible: p = k (rho - rho0) (Müller, Charypar & Gross 2003)
  dfsph = 1,        // divergence-free SPH (Bender & Koschier 2015, 2017): dfsph_solver.h
};

// All values are held as double so that one table can describe them; integer and boolean
// parameters are checked to be whole numbers (booleans 0 or 1), choices to be the index of one of
// their names (parameter_choices).
struct Parameters {
  double particle_count = 20000;  // requested number of particles (restart)
  double time_step = 0.004;       // s, largest step allowed; the limits may sub-step it
  double rotation_speed = 0.0;    // rad/s about the box's rotation axis
  // mu, Pa s. Far above water (1e-3): at h ~ 5 cm this SPH needs it to damp the acoustic noise
  // of p = k (rho - rho0) within a second or so (a column at rest: 0.95 m/s after 1 s at 0.5 Pa s,
  // tests/sim). At 1e-3 that noise stays (energy is kept, not added: tests/sim).
  double viscosity = 5.0;
  double stiffness = 1000.0;        // k in p = k (rho - rho0), m^2/s^2 (c = sqrt(k))
  double rest_density = 1000.0;     // rho0, kg/m^3 (restart)
  double surface_tension = 0.0728;  // sigma, N/m
  double surface_threshold = 0.0;   // |grad c| below which no surface force acts, 1/m (0: the layer
                                    // ramp alone picks the surface, surface_tension_stage.cpp)
  double gravity = 9.81;            // m/s^2, along -y in the world frame
  double restitution = 0.3;         // normal velocity kept at a wall, 0..1
  double adaptive_time_step =
      1;  // 1: obey the stability limits; 0: the original program's fixed step
  double clamp_negative_pressure = 1;  // 1: p >= 0 (no tensile pull at the free surface)
  double support_ratio = 2.0;          // h / particle spacing (restart)
  double solver = 0;                   // Solver: 0 mueller2003, 1 dfsph
  // DFSPH (dfsph_solver.h): the constant-density solve stops when the mean density error
  // |rho* - rho0|/rho0 over the particles where it acts is below this; the divergence-free solve
  // when the mean |D rho/Dt| dt/rho0 is; neither takes more than dfsph_max_iterations corrections.
  double dfsph_density_tolerance = 0.0002;
  double dfsph_divergence_tolerance = 0.001;
  // The cap: 200, not 100, since a column at rest 0.3 m deep at the 4 ms step (3211 particles)
  // needed more than 100 in some steps, and the residual the cap left kept it moving: largest RMS
  // speed 0.016-0.023 m/s at a cap of 100, 0.0115-0.0119 at 200 with as many corrections a step
  // (51-53), and the same at 300 and 1000 (DfsphScene.ColumnAtRestIsHydrostaticAndStill).
  double dfsph_max_iterations = 200;
  // Tangential velocity of the wall ghosts relative to the wall, as a fraction of the mirrored
  // particle's: 1 free slip, 0 no slip (reversed, so the velocity interpolates to zero at the
  // wall). Acts through the viscosity term (wall_ghosts.h). Water at a wall is no-slip (0); the
  // default stays free slip while Müller's solver under no slip leaves a fixed submerged box
  // 7-13% short of Archimedes for seconds after the start (README, "Walls with friction").
  double wall_slip = 1;
};

// The solver a parameter set selects.
inline Solver solver_of(const Parameters& p) {
  return p.solver == 1 ? Solver::dfsph : Solver::mueller2003;
}

// What a table says of one parameter, whatever values struct holds it.
struct ParameterSpec {
  std::string_view name;
  std::string_view unit;  // "" for dimensionless
  std::string_view description;
  ParamKind kind;
  double min;
  double max;
  double default_value;
  bool needs_restart;  // takes effect only when the scene is rebuilt
};

// A table entry: the spec, the member of `Values` it sets, and the pressure solvers it acts in
// (names of the `solver` choice, parameter_choices("solver")); empty when it acts in every solver.
// The wire State carries the list (ParameterState.solvers), so that a viewer offers a solver's own
// controls and greys out the others' (tests/server/codec_test.cpp guards the names).
template <typename Values>
struct ParameterEntry : ParameterSpec {
  double Values::*field;
  std::span<const std::string_view> solvers{};
};

using ParameterInfo = ParameterEntry<Parameters>;

// The entry of `table` named `name`, nullptr when there is none.
template <typename Values>
const ParameterEntry<Values>* find_entry(std::span<const ParameterEntry<Values>> table,
                                         std::string_view name) {
  for (const auto& p : table)
    if (p.name == name) return &p;
  return nullptr;
}

// "a, b, c": the names of `table`.
template <typename Values>
std::string entry_names(std::span<const ParameterEntry<Values>> table) {
  std::string out;
  for (const auto& p : table) {
    if (!out.empty()) out += ", ";
    out += p.name;
  }
  return out;
}

std::span<const ParameterInfo> parameter_table();

// nullptr when there is no parameter of that name.
const ParameterInfo* find_parameter(std::string_view name);

// An error message naming the parameter, the value and the allowed range, or nullopt when the
// value is allowed. Non-finite values, non-integers for integer parameters and values other than
// 0/1 for switches are refused.
std::optional<std::string> check_parameter(const ParameterSpec& info, double value);
std::optional<std::string> check_parameter(std::string_view name, double value);

// The names of a ParamKind::choice parameter, by value (empty for every other parameter).
std::span<const std::string_view> parameter_choices(std::string_view name);
// The name of a choice's value ("" when it is not one of them).
std::string_view choice_name(std::string_view parameter, double value);

// Reads a value as a user writes it: a number, or for a choice one of its names. Returns the
// error (naming the parameter and, for a choice, the names allowed) or sets value; the value is
// then also checked with check_parameter.
std::optional<std::string> parse_parameter(std::string_view name, std::string_view text,
                                           double& value);

// "a, b, c": the known names, for "unknown parameter" messages.
std::string parameter_names();

std::string_view to_string(ParamKind kind);

}  // namespace sph
