// The panel's logic without a window: one set command per drag with the value released, sliders
// that follow states from elsewhere, no way to produce an out-of-range value, pending values.
#include "slider_model.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "wire_encode.h"
#include "sph/parameters.h"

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

TEST(SliderModel, HasTheSeedsSixSlidersInOrder) {
  SliderModel m;
  ASSERT_EQ(m.sliders().size(), 6u);
  const char* names[] = {"viscosity",      "stiffness", "surface_tension",
                         "particle_count", "time_step", "rotation_speed"};
  for (std::size_t i = 0; i < 6; ++i) EXPECT_EQ(m.slider(i).spec.parameter, names[i]);
  EXPECT_EQ(m.slider(3).spec.label, "Particles");
  EXPECT_EQ(m.slider(4).spec.label, "Timestep");
  EXPECT_EQ(m.slider(5).spec.label, "Rotation Speed");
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

}  // namespace
}  // namespace sph::viewer
