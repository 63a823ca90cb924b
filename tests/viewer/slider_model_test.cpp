// The panel's logic without a window: one set command per drag with the value released, sliders
// that follow states from elsewhere, no way to produce an out-of-range value, pending values.
#include "slider_model.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "solver_hud.h"
#include "sph/parameters.h"
#include "wire_encode.h"

namespace sph::viewer {
namespace {

// A State as the server builds it, from the real parameter table (common/codec.h).
v1::State make_state(std::uint64_t revision, const Parameters& requested,
                     const Parameters& in_effect, bool may_steer = true) {
  v1::State s;
  s.set_revision(revision);
  s.set_may_steer(may_steer);
  net::fill_parameters(requested, in_effect, server::ServerParameters{}, s);
  return s;
}

v1::State make_state(std::uint64_t revision, const Parameters& p = {}, bool may_steer = true) {
  return make_state(revision, p, p, may_steer);
}

std::size_t index(const SliderModel& m, const char* name) {
  auto i = m.index_of(name);
  EXPECT_TRUE(i.has_value()) << name;
  return i.value_or(0);
}

std::vector<std::string> names_in(const SliderModel& m, const std::vector<std::size_t>& order) {
  std::vector<std::string> out;
  for (std::size_t i : order) out.push_back(m.slider(i).spec.parameter);
  return out;
}

// The parameters the panel offers, in the order it draws them.
std::vector<std::string> drawn(const SliderModel& m) {
  return names_in(m, m.display_order());
}

std::vector<std::string> enabled_ones(const SliderModel& m) {
  std::vector<std::size_t> on;
  for (std::size_t i = 0; i < m.sliders().size(); ++i)
    if (m.enabled(i)) on.push_back(i);
  return names_in(m, on);
}

Parameters with_solver(Solver solver) {
  Parameters p;
  p.solver = double(solver);
  return p;
}

using Names = std::vector<std::string>;

TEST(SliderModel, HasTheSeedsSixSlidersInOrderAfterTheSolverChoice) {
  SliderModel m;
  // Before any state nothing is solver-specific: the specs' order.
  EXPECT_EQ(drawn(m),
            (Names{"solver", "viscosity", "stiffness", "dfsph_density_tolerance",
                   "dfsph_divergence_tolerance", "dfsph_max_iterations", "surface_tension",
                   "particle_count", "time_step", "rotation_speed", "wall_slip"}));
  EXPECT_EQ(m.slider(index(m, "particle_count")).spec.label, "Particles");
  EXPECT_EQ(m.slider(index(m, "time_step")).spec.label, "Timestep");
  EXPECT_EQ(m.slider(index(m, "rotation_speed")).spec.label, "Rotation Speed");
}

// The walls' friction (issue 14): a linear 0..1 slider under either solver that shows the
// server's value, and a drag sends one set of the value released.
TEST(SliderModel, TheWallSlipIsALinearSliderUnderBothSolvers) {
  for (const Solver solver : {Solver::mueller2003, Solver::dfsph}) {
    SliderModel m;
    m.apply_state(make_state(1, with_solver(solver)));
    const std::size_t i = index(m, "wall_slip");
    const Slider& s = m.slider(i);
    EXPECT_EQ(s.spec.label, "Wall slip");
    EXPECT_TRUE(s.known);
    EXPECT_DOUBLE_EQ(s.min, 0.0);
    EXPECT_DOUBLE_EQ(s.max, 1.0);
    EXPECT_FALSE(s.logarithmic());
    EXPECT_DOUBLE_EQ(s.value, Parameters{}.wall_slip);
    EXPECT_TRUE(m.enabled(i));
    EXPECT_DOUBLE_EQ(m.edit(i, 0.5), 0.5);
    const auto request = m.commit(i);
    ASSERT_TRUE(request.has_value());
    EXPECT_EQ(request->parameter, "wall_slip");
    EXPECT_DOUBLE_EQ(request->value, 0.5);
  }
}

TEST(SliderModel, TheSolverIsAChoiceOfTheNamesTheStateGives) {
  SliderModel m;
  m.apply_state(make_state(1));
  const std::size_t i = index(m, "solver");
  const Slider& s = m.slider(i);
  EXPECT_EQ(s.kind, "choice");
  EXPECT_EQ(s.choices, (Names{"mueller2003", "dfsph"}));
  EXPECT_EQ(s.shown_choice(), "mueller2003");
  EXPECT_EQ(m.solver(), "mueller2003");
  // A pick is an index of the names, nothing between or beyond them.
  EXPECT_DOUBLE_EQ(m.edit(i, 0.7), 1.0);
  EXPECT_DOUBLE_EQ(m.edit(i, 9.0), 1.0);
  EXPECT_DOUBLE_EQ(m.edit(i, -3.0), 0.0);
  m.edit(i, 1.0);
  EXPECT_EQ(m.slider(i).shown_choice(), "dfsph");
  auto request = m.commit(i);
  ASSERT_TRUE(request.has_value());
  EXPECT_EQ(request->parameter, "solver");
  EXPECT_DOUBLE_EQ(request->value, 1.0);
  EXPECT_FALSE(check_parameter("solver", request->value).has_value());
  // Only names can be picked, even from a state whose range says more.
  {
    SliderModel wide;
    v1::State state = make_state(1);
    for (auto& p : *state.mutable_parameters())
      if (p.name() == "solver") p.set_max(5);
    wide.apply_state(state);
    EXPECT_DOUBLE_EQ(wide.edit(i, 4.0), 1.0);
  }
  // The controls follow the server's solver, not the pick: until the reply Müller's stay on.
  EXPECT_EQ(m.solver(), "mueller2003");
  EXPECT_TRUE(m.enabled(index(m, "stiffness")));
  const v1::State after = make_state(2, with_solver(Solver::dfsph));
  m.set_replied("solver", true, "", &after);
  EXPECT_EQ(m.solver(), "dfsph");
  EXPECT_EQ(m.slider(i).shown_choice(), "dfsph");
}

TEST(SliderModel, UnderMuellersSolverItsStiffnessIsOnAndDfsphControlsAreGreyed) {
  SliderModel m;
  m.apply_state(make_state(1, with_solver(Solver::mueller2003)));
  EXPECT_EQ(enabled_ones(m), (Names{"solver", "viscosity", "stiffness", "surface_tension",
                                    "particle_count", "time_step", "rotation_speed", "wall_slip"}));
  EXPECT_EQ(drawn(m),
            (Names{"solver", "viscosity", "stiffness", "dfsph_density_tolerance",
                   "dfsph_divergence_tolerance", "dfsph_max_iterations", "surface_tension",
                   "particle_count", "time_step", "rotation_speed", "wall_slip"}));
  // A greyed control takes no input and sends nothing, and says why.
  const std::size_t tol = index(m, "dfsph_density_tolerance");
  const double before = m.slider(tol).shown;
  EXPECT_DOUBLE_EQ(m.edit(tol, 0.05), before);
  EXPECT_FALSE(m.commit(tol).has_value());
  const std::string why = m.disabled_reason(tol);
  EXPECT_NE(why.find("dfsph"), std::string::npos) << why;
  EXPECT_NE(why.find("runs mueller2003"), std::string::npos) << why;
  EXPECT_EQ(m.disabled_reason(index(m, "stiffness")), "");
}

TEST(SliderModel, UnderDfsphItsOwnControlsTakeTheStiffnessSlidersPlace) {
  SliderModel m;
  m.apply_state(make_state(1, with_solver(Solver::dfsph)));
  EXPECT_EQ(m.solver(), "dfsph");
  EXPECT_EQ(enabled_ones(m),
            (Names{"solver", "viscosity", "dfsph_density_tolerance", "dfsph_divergence_tolerance",
                   "dfsph_max_iterations", "surface_tension", "particle_count", "time_step",
                   "rotation_speed", "wall_slip"}));
  EXPECT_EQ(drawn(m),
            (Names{"solver", "viscosity", "dfsph_density_tolerance", "dfsph_divergence_tolerance",
                   "dfsph_max_iterations", "stiffness", "surface_tension", "particle_count",
                   "time_step", "rotation_speed", "wall_slip"}));
  const std::size_t k = index(m, "stiffness");
  EXPECT_DOUBLE_EQ(m.edit(k, 5000), Parameters{}.stiffness);
  EXPECT_FALSE(m.commit(k).has_value());
  EXPECT_NE(m.disabled_reason(k).find("mueller2003"), std::string::npos) << m.disabled_reason(k);
  // Its own controls take input as any slider.
  const std::size_t cap = index(m, "dfsph_max_iterations");
  EXPECT_DOUBLE_EQ(m.edit(cap, 12.4), 12.0);
  auto request = m.commit(cap);
  ASSERT_TRUE(request.has_value());
  EXPECT_EQ(request->parameter, "dfsph_max_iterations");
}

TEST(SliderModel, ASolverSwitchedElsewhereSwapsTheControls) {
  SliderModel m;
  m.apply_state(make_state(1));
  EXPECT_TRUE(m.enabled(index(m, "stiffness")));
  m.apply_state(make_state(2, with_solver(Solver::dfsph)), StateSource::published);
  EXPECT_FALSE(m.enabled(index(m, "stiffness")));
  EXPECT_TRUE(m.enabled(index(m, "dfsph_density_tolerance")));
  m.apply_state(make_state(3, with_solver(Solver::mueller2003)), StateSource::published);
  EXPECT_TRUE(m.enabled(index(m, "stiffness")));
  EXPECT_FALSE(m.enabled(index(m, "dfsph_density_tolerance")));
}

TEST(SliderModel, AServerThatNamesNoSolversGreysNothingOut) {
  SliderModel m;
  v1::State old = make_state(1, with_solver(Solver::dfsph));
  for (auto& p : *old.mutable_parameters()) p.clear_solvers();
  m.apply_state(old);
  for (std::size_t i = 0; i < m.sliders().size(); ++i)
    EXPECT_TRUE(m.enabled(i)) << m.slider(i).spec.parameter;
  // Nor does one whose solver is none of its names: no solver is known to be running.
  v1::State odd = make_state(2, with_solver(Solver::dfsph));
  for (auto& p : *odd.mutable_parameters())
    if (p.name() == "solver") p.set_value(7);
  m.apply_state(odd);
  EXPECT_EQ(m.solver(), "");
  for (std::size_t i = 0; i < m.sliders().size(); ++i)
    EXPECT_TRUE(m.enabled(i)) << m.slider(i).spec.parameter;
}

TEST(SliderModel, AParameterTheNextStateLeavesOutForgetsWhatTheLastSaid) {
  SliderModel m;
  m.apply_state(make_state(1, with_solver(Solver::dfsph)));
  const std::size_t tol = index(m, "dfsph_density_tolerance");
  ASSERT_EQ(m.slider(tol).solvers, Names{"dfsph"});
  v1::State without = make_state(2, with_solver(Solver::dfsph));
  auto* params = without.mutable_parameters();
  for (int i = 0; i < params->size(); ++i)
    if (params->Get(i).name() == "dfsph_density_tolerance") params->DeleteSubrange(i, 1);
  m.apply_state(without);
  EXPECT_FALSE(m.slider(tol).known);
  EXPECT_FALSE(m.enabled(tol));
  EXPECT_TRUE(m.slider(tol).solvers.empty());
  EXPECT_NE(m.disabled_reason(tol).find("does not describe"), std::string::npos);
}

TEST(SliderModel, WatchOnlyClientsAreToldWhyNothingMoves) {
  SliderModel m;
  m.apply_state(make_state(1, Parameters{}, /*may_steer=*/false));
  const std::size_t k = index(m, "stiffness");
  EXPECT_FALSE(m.enabled(k));
  EXPECT_NE(m.disabled_reason(k).find("watch"), std::string::npos);
}

TEST(SliderModel, ReadOnlyAndSendsNothingBeforeAnyState) {
  SliderModel m;
  EXPECT_TRUE(m.read_only());
  m.edit(0, 3.0);
  EXPECT_FALSE(m.commit(0).has_value());
}

TEST(SliderModel, RangesAndValuesComeFromTheState) {
  SliderModel m;
  Parameters p;
  p.viscosity = 2.5;
  m.apply_state(make_state(1, p));
  const Slider& s = m.slider(index(m, "viscosity"));
  EXPECT_TRUE(s.known);
  EXPECT_DOUBLE_EQ(s.shown, 2.5);
  EXPECT_DOUBLE_EQ(s.min, find_parameter("viscosity")->min);
  EXPECT_DOUBLE_EQ(s.max, find_parameter("viscosity")->max);
  EXPECT_EQ(s.unit, "Pa s");
}

TEST(SliderModel, OneDragSendsExactlyOneSetWithTheReleasedValue) {
  SliderModel m;
  m.apply_state(make_state(1));
  const std::size_t i = index(m, "viscosity");
  // A drag produces many intermediate values; only the last one goes out.
  for (double v : {0.7, 1.1, 2.0, 3.25}) m.edit(i, v);
  auto request = m.commit(i);
  ASSERT_TRUE(request.has_value());
  EXPECT_EQ(request->parameter, "viscosity");
  EXPECT_DOUBLE_EQ(request->value, 3.25);
  // Nothing more until the user moves it again.
  EXPECT_FALSE(m.commit(i).has_value());
}

TEST(SliderModel, ReleasingAtTheCurrentValueSendsNothing) {
  SliderModel m;
  m.apply_state(make_state(1));
  const std::size_t i = index(m, "stiffness");
  m.edit(i, 5000);
  m.edit(i, Parameters{}.stiffness);
  EXPECT_FALSE(m.commit(i).has_value());
}

TEST(SliderModel, OutOfRangeValuesCannotBeProduced) {
  SliderModel m;
  m.apply_state(make_state(1));
  const std::size_t visc = index(m, "viscosity");
  const double max = find_parameter("viscosity")->max;
  EXPECT_DOUBLE_EQ(m.edit(visc, max * 10), max);
  auto request = m.commit(visc);
  ASSERT_TRUE(request.has_value());
  EXPECT_DOUBLE_EQ(request->value, max);
  EXPECT_FALSE(check_parameter("viscosity", request->value).has_value());

  const std::size_t dt = index(m, "time_step");
  EXPECT_DOUBLE_EQ(m.edit(dt, -1.0), find_parameter("time_step")->min);
  // Not a number never leaves: the slider keeps the server's value and sends nothing.
  m.commit(dt);
  m.edit(dt, std::numeric_limits<double>::quiet_NaN());
  EXPECT_TRUE(std::isfinite(m.slider(dt).shown));

  const std::size_t n = index(m, "particle_count");
  EXPECT_DOUBLE_EQ(m.edit(n, 1234.6), 1235.0);  // integers stay whole
  auto count = m.commit(n);
  ASSERT_TRUE(count.has_value());
  EXPECT_FALSE(check_parameter("particle_count", count->value).has_value());
}

TEST(SliderModel, StateFromElsewhereMovesTheSlider) {
  SliderModel m;
  m.apply_state(make_state(1));
  Parameters p;
  p.surface_tension = 0.5;
  p.rotation_speed = -2.0;
  EXPECT_TRUE(m.apply_state(make_state(2, p)));
  EXPECT_DOUBLE_EQ(m.slider(index(m, "surface_tension")).shown, 0.5);
  EXPECT_DOUBLE_EQ(m.slider(index(m, "rotation_speed")).shown, -2.0);
}

TEST(SliderModel, StaleStatesAreIgnored) {
  SliderModel m;
  Parameters p;
  p.viscosity = 4.0;
  m.apply_state(make_state(5, p));
  EXPECT_FALSE(m.apply_state(make_state(4)));
  EXPECT_DOUBLE_EQ(m.slider(index(m, "viscosity")).shown, 4.0);
  // A restarted server starts counting again; reset_state takes its first state anyway.
  m.reset_state(make_state(1));
  EXPECT_DOUBLE_EQ(m.slider(index(m, "viscosity")).shown, Parameters{}.viscosity);
  EXPECT_EQ(m.revision(), 1u);
}

TEST(SliderModel, HeldSliderIsNotMovedByOthersButTheRestFollow) {
  SliderModel m;
  m.apply_state(make_state(1));
  const std::size_t visc = index(m, "viscosity");
  m.edit(visc, 7.0);
  Parameters p;
  p.viscosity = 1.0;
  p.stiffness = 3000;
  m.apply_state(make_state(2, p));
  EXPECT_DOUBLE_EQ(m.slider(visc).shown, 7.0);
  EXPECT_DOUBLE_EQ(m.slider(index(m, "stiffness")).shown, 3000);
  auto request = m.commit(visc);
  ASSERT_TRUE(request.has_value());
  EXPECT_DOUBLE_EQ(request->value, 7.0);
}

TEST(SliderModel, SentValueIsShownUntilTheReplyThenTheServersValue) {
  SliderModel m;
  m.apply_state(make_state(1));
  const std::size_t visc = index(m, "viscosity");
  m.edit(visc, 9.0);
  ASSERT_TRUE(m.commit(visc));
  // A state published before the server saw our change must not snap the slider back.
  m.apply_state(make_state(2));
  EXPECT_DOUBLE_EQ(m.slider(visc).shown, 9.0);
  Parameters p;
  p.viscosity = 9.0;
  const v1::State after = make_state(3, p);
  m.set_replied("viscosity", true, "", &after);
  EXPECT_DOUBLE_EQ(m.slider(visc).shown, 9.0);
  EXPECT_FALSE(m.slider(visc).sent.has_value());
}

TEST(SliderModel, RefusedSetGoesBackAndKeepsTheMessage) {
  SliderModel m;
  m.apply_state(make_state(1));
  const std::size_t visc = index(m, "viscosity");
  m.edit(visc, 9.0);
  ASSERT_TRUE(m.commit(visc));
  const v1::State unchanged = make_state(1);
  m.set_replied("viscosity", false, "viscosity = 9: refused", &unchanged);
  EXPECT_DOUBLE_EQ(m.slider(visc).shown, Parameters{}.viscosity);
  EXPECT_EQ(m.slider(visc).error, "viscosity = 9: refused");
  // A timeout (no reply, no state) also puts it back.
  m.edit(visc, 8.0);
  ASSERT_TRUE(m.commit(visc));
  m.set_replied("viscosity", false, "no reply", nullptr);
  EXPECT_DOUBLE_EQ(m.slider(visc).shown, Parameters{}.viscosity);
}

TEST(SliderModel, ParticleCountWaitingForRestartShowsAsPending) {
  SliderModel m;
  m.apply_state(make_state(1));
  const std::size_t n = index(m, "particle_count");
  EXPECT_FALSE(m.slider(n).pending());
  m.edit(n, 5000);
  ASSERT_TRUE(m.commit(n));
  EXPECT_TRUE(m.slider(n).pending());  // sent, not yet confirmed

  Parameters requested, running;
  requested.particle_count = 5000;
  const v1::State pending = make_state(2, requested, running);
  m.set_replied("particle_count", true, "", &pending);
  EXPECT_TRUE(m.slider(n).pending());
  EXPECT_DOUBLE_EQ(m.slider(n).shown, 5000);
  EXPECT_DOUBLE_EQ(m.slider(n).value, running.particle_count);

  // After a restart the value is in effect and nothing waits.
  m.apply_state(make_state(3, requested, requested));
  EXPECT_FALSE(m.slider(n).pending());
  EXPECT_DOUBLE_EQ(m.slider(n).shown, 5000);
}

TEST(SliderModel, NonRestartParametersAreNeverPending) {
  SliderModel m;
  m.apply_state(make_state(1));
  const std::size_t visc = index(m, "viscosity");
  m.edit(visc, 3.0);
  ASSERT_TRUE(m.commit(visc));
  EXPECT_FALSE(m.slider(visc).pending());
}

TEST(SliderModel, WatchOnlyClientsCannotSteer) {
  SliderModel m;
  m.apply_state(make_state(1, Parameters{}, /*may_steer=*/false));
  EXPECT_TRUE(m.read_only());
  const std::size_t visc = index(m, "viscosity");
  EXPECT_DOUBLE_EQ(m.edit(visc, 5.0), Parameters{}.viscosity);
  EXPECT_FALSE(m.commit(visc).has_value());
}

// replied() tells a read-only panel that knows (the server said "watch only") from one that does
// not know yet: the end-to-end watch-only tests wait for it, so that they check the server's
// answer and not the state before it.
TEST(SliderModel, RepliedOnlyAfterAReplyEvenAStaleOne) {
  SliderModel m;
  EXPECT_FALSE(m.replied());
  m.apply_state(make_state(2, Parameters{}), StateSource::published);
  EXPECT_FALSE(m.replied());
  m.apply_state(make_state(1, Parameters{}, /*may_steer=*/false), StateSource::reply);  // stale
  EXPECT_TRUE(m.replied());
  EXPECT_TRUE(m.read_only());
  SliderModel fresh;
  fresh.reset_state(make_state(1, Parameters{}), StateSource::reply);
  EXPECT_TRUE(fresh.replied());
  EXPECT_FALSE(fresh.read_only());
}

TEST(SliderModel, OnlyRepliesDecideWhetherThisClientMaySteer) {
  SliderModel m;
  // Published states go to every client; one saying "may steer" does not unlock the panel.
  Parameters p;
  p.viscosity = 1.5;
  m.apply_state(make_state(1, p), StateSource::published);
  EXPECT_DOUBLE_EQ(m.slider(index(m, "viscosity")).shown, 1.5);
  EXPECT_TRUE(m.read_only());
  m.apply_state(make_state(1, p, /*may_steer=*/false), StateSource::reply);
  EXPECT_TRUE(m.read_only());
  m.apply_state(make_state(2, p, /*may_steer=*/true), StateSource::published);
  EXPECT_TRUE(m.read_only());
  // A (stale) reply that says we may steer does.
  m.apply_state(make_state(1, p, /*may_steer=*/true), StateSource::reply);
  EXPECT_FALSE(m.read_only());
}

TEST(SliderModel, WideRangesUseALogarithmicScale) {
  SliderModel m;
  m.apply_state(make_state(1));
  EXPECT_TRUE(m.slider(index(m, "stiffness")).logarithmic());
  EXPECT_TRUE(m.slider(index(m, "time_step")).logarithmic());
  EXPECT_FALSE(m.slider(index(m, "viscosity")).logarithmic());       // starts at 0
  EXPECT_FALSE(m.slider(index(m, "rotation_speed")).logarithmic());  // crosses 0
}

TEST(SliderModel, ParameterMissingFromTheStateStaysDisabled) {
  SliderModel m(std::vector<SliderSpec>{{"no_such_parameter", "Ghost"}});
  m.apply_state(make_state(1));
  EXPECT_FALSE(m.slider(0).known);
  m.edit(0, 1.0);
  EXPECT_FALSE(m.commit(0).has_value());
}

// The HUD's solver lines (solver_hud.h), from a step's statistics and the state's values.
std::string joined(const std::vector<HudLine>& lines) {
  std::string out;
  for (const auto& l : lines) out += l.text + "\n";
  return out;
}

TEST(SolverHud, DfsphShowsItsIterationsErrorsAgainstTolerancesAndCapHits) {
  SliderModel m;
  Parameters p = with_solver(Solver::dfsph);
  p.dfsph_density_tolerance = 0.0005;
  p.dfsph_divergence_tolerance = 0.002;
  p.dfsph_max_iterations = 40;
  m.apply_state(make_state(1, p));
  v1::StepStats st;
  st.set_solver("dfsph");
  st.set_substeps(2);
  st.set_density_iterations(12);
  st.set_divergence_iterations(6);
  st.set_solver_density_error(0.00031);
  st.set_solver_divergence_error(0.0017);
  const auto lines = solver_hud_lines(st, m);
  const std::string text = joined(lines);
  EXPECT_NE(text.find("density 12, divergence 6 per step (6.0, 3.0 per sub-step)"),
            std::string::npos)
      << text;
  EXPECT_NE(text.find("density 0.031 % (tolerance 0.05 %)"), std::string::npos) << text;
  EXPECT_NE(text.find("divergence 0.17 % (tolerance 0.2 %)"), std::string::npos) << text;
  EXPECT_NE(text.find("0 of 4 solves this step (cap 40 iterations)"), std::string::npos) << text;
  for (const auto& l : lines) EXPECT_FALSE(l.warning) << l.text;
  // A solve stopped by the cap is counted and stands out.
  st.set_iteration_cap_hits(3);
  const auto capped = solver_hud_lines(st, m);
  EXPECT_NE(joined(capped).find("3 of 4 solves"), std::string::npos) << joined(capped);
  EXPECT_TRUE(
      std::any_of(capped.begin(), capped.end(), [](const HudLine& l) { return l.warning; }));
}

TEST(SolverHud, MuellerShowsItsStiffnessAndNoIterations) {
  SliderModel m;
  Parameters p;
  p.stiffness = 2500;
  m.apply_state(make_state(1, p));
  v1::StepStats st;
  st.set_solver("mueller2003");
  const std::string text = joined(solver_hud_lines(st, m));
  EXPECT_NE(text.find("mueller2003"), std::string::npos) << text;
  EXPECT_NE(text.find("k 2500 m^2/s^2, sound speed 50 m/s"), std::string::npos) << text;
  EXPECT_EQ(text.find("Iterations"), std::string::npos) << text;
  EXPECT_EQ(text.find("Cap hits"), std::string::npos) << text;
  // A frame that names no solver (an older server) adds nothing.
  EXPECT_TRUE(solver_hud_lines(v1::StepStats{}, m).empty());
}

TEST(BodyHud, CountsTheFluidInsideAndPutBackAndWarnsOnlyWhenAnyIsInside) {
  v1::StepStats st;
  EXPECT_FALSE(body_hud_line(st, 0)) << "a scene without bodies has no bodies line";
  const auto quiet = body_hud_line(st, 2);
  ASSERT_TRUE(quiet);
  EXPECT_EQ(quiet->text, "Bodies       2, fluid inside 0");
  EXPECT_FALSE(quiet->warning);
  st.set_body_corrections(5);
  st.set_body_penetration_max(0.0012);
  const auto put_back = body_hud_line(st, 2);
  ASSERT_TRUE(put_back);
  EXPECT_EQ(put_back->text,
            "Bodies       2, fluid inside 0, 5 put back this step (deepest 1.2 mm)");
  EXPECT_FALSE(put_back->warning) << "put back is the safety net working, not a fault";
  st.set_fluid_inside_bodies(3);
  const auto inside = body_hud_line(st, 2);
  ASSERT_TRUE(inside);
  EXPECT_NE(inside->text.find("fluid inside 3"), std::string::npos) << inside->text;
  EXPECT_TRUE(inside->warning);
}

}  // namespace
}  // namespace sph::viewer
