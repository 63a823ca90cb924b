// The command semantics without sockets: handle_command on a small scene.
#include "command_handler.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "codec.h"
#include "topics.h"

namespace sph::server {
namespace {

SceneDesc small_scene() {
  SceneDesc s = default_scene();
  s.params.particle_count = 300;
  return s;
}

v1::Command command() {
  v1::Command c;
  c.set_protocol_version(net::kProtocolVersion);
  c.set_request_id(7);
  return c;
}

v1::Command set(std::initializer_list<std::pair<const char*, double>> values) {
  v1::Command c = command();
  for (const auto& [k, v] : values) (*c.mutable_set()->mutable_values())[k] = v;
  return c;
}

double value(const v1::State& s, const char* name) {
  const auto* p = net::find_parameter(s, name);
  return p ? p->value() : std::nan("");
}

class CommandHandler : public ::testing::Test {
 protected:
  SimState state{small_scene(), 5000, ServerParameters{}};
};

TEST_F(CommandHandler, SetAppliesAllValuesAndBumpsRevision) {
  const auto out = handle_command(set({{"viscosity", 2}, {"stiffness", 3000}}), state);
  ASSERT_TRUE(out.reply.ok()) << out.reply.error();
  EXPECT_TRUE(out.changed);
  EXPECT_EQ(out.reply.request_id(), 7u);
  EXPECT_EQ(out.reply.state().revision(), 2u);
  EXPECT_EQ(value(out.reply.state(), "viscosity"), 2);
  EXPECT_EQ(value(out.reply.state(), "stiffness"), 3000);
  EXPECT_EQ(state.sim.parameters().viscosity, 2);
}

TEST_F(CommandHandler, SetReachesTheServerTableAllOrNothing) {
  auto out = handle_command(set({{"mesh_rate", 5}, {"viscosity", 2}}), state);
  ASSERT_TRUE(out.reply.ok()) << out.reply.error();
  EXPECT_EQ(state.server.mesh_rate, 5);
  EXPECT_EQ(value(out.reply.state(), "mesh_rate"), 5);
  // A bad server value leaves both tables as they were and says whose it is.
  out = handle_command(set({{"mesh_spacing", 99}, {"viscosity", 3}}), state);
  EXPECT_EQ(out.reply.code(), v1::BAD_PARAMETER);
  EXPECT_NE(out.reply.error().find("server parameter"), std::string::npos) << out.reply.error();
  EXPECT_EQ(state.server.mesh_spacing, ServerParameters{}.mesh_spacing);
  EXPECT_EQ(state.sim.parameters().viscosity, 2);
}

TEST_F(CommandHandler, BadSetChangesNothing) {
  const double mu = state.sim.parameters().viscosity;
  for (const auto& cmd : {set({{"viscosity", 2}, {"no_such", 1}}), set({{"viscosity", -1}}),
                          set({{"viscosity", 2}, {"gravity", std::nan("")}}),
                          set({{"stiffness", std::numeric_limits<double>::infinity()}}),
                          set({{"adaptive_time_step", 0.5}})}) {
    const auto out = handle_command(cmd, state);
    EXPECT_FALSE(out.reply.ok());
    EXPECT_EQ(out.reply.code(), v1::BAD_PARAMETER);
    EXPECT_FALSE(out.reply.error().empty());
    EXPECT_FALSE(out.changed);
    EXPECT_EQ(out.reply.state().revision(), 1u);
  }
  EXPECT_EQ(state.sim.parameters().viscosity, mu);
}

TEST_F(CommandHandler, ParticleCountBeyondTheLimitIsAResourceError) {
  const auto out = handle_command(set({{"particle_count", 6000}}), state);
  EXPECT_EQ(out.reply.code(), v1::RESOURCE_LIMIT);
  EXPECT_NE(out.reply.error().find("memory limit of 5000"), std::string::npos) << out.reply.error();
}

TEST_F(CommandHandler, RestartAppliesPendingCountAndKeepsOtherValues) {
  ASSERT_TRUE(handle_command(set({{"particle_count", 600}, {"viscosity", 1.5}}), state).reply.ok());
  const v1::State pending_state = make_state(state);
  const auto* pending = net::find_parameter(pending_state, "particle_count");
  ASSERT_TRUE(pending && pending->has_pending());
  EXPECT_EQ(pending->pending_value(), 600);
  const std::size_t before = state.sim.particles().size();
  v1::Command c = command();
  c.mutable_restart();
  const auto out = handle_command(c, state);
  ASSERT_TRUE(out.reply.ok());
  EXPECT_GT(state.sim.particles().size(), before);
  EXPECT_EQ(out.reply.state().particle_count(), state.sim.particles().size());
  EXPECT_FALSE(net::find_parameter(out.reply.state(), "particle_count")->has_pending());
  EXPECT_EQ(value(out.reply.state(), "particle_count"), 600);
  EXPECT_EQ(value(out.reply.state(), "viscosity"), 1.5);
  EXPECT_EQ(out.reply.state().frame(), 0u);
}

// The centre of mass of the particles (their order changes with every sort by cell).
Eigen::Vector3d centre_of_mass(const Particles& ps) {
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  for (const auto& x : ps.position) sum += x.cast<double>();
  return sum / double(ps.size());
}

// What the panel says next to the solver choice (viewer/panel.cpp): `solver` is a live parameter,
// so switching it keeps the particles, their velocities, the step count and the time, and the next
// step is the other solver's.
TEST_F(CommandHandler, SwitchingTheSolverKeepsTheParticlesAndTheTime) {
  for (int i = 0; i < 40; ++i) state.sim.step();  // the column falls: it moves and has speed
  const Eigen::Vector3d start = centre_of_mass(Simulation(small_scene()).particles());
  const Eigen::Vector3d before = centre_of_mass(state.sim.particles());
  const double energy = state.sim.last_stats().kinetic_energy;
  const std::uint64_t frame = state.sim.frame();
  const double time = state.sim.time();
  const std::size_t count = state.sim.particles().size();
  ASSERT_GT((before - start).norm(), 0.01);
  ASSERT_GT(energy, 0);

  const auto out = handle_command(set({{"solver", 1}}), state);
  ASSERT_TRUE(out.reply.ok()) << out.reply.error();
  EXPECT_EQ(value(out.reply.state(), "solver"), 1);
  EXPECT_FALSE(net::find_parameter(out.reply.state(), "solver")->has_pending());
  EXPECT_EQ(out.reply.state().frame(), frame);
  EXPECT_EQ(out.reply.state().sim_time(), time);
  EXPECT_EQ(state.sim.particles().size(), count);
  EXPECT_EQ(centre_of_mass(state.sim.particles()), before);

  const StepStats& next = state.sim.step();
  EXPECT_EQ(next.solver, int(Solver::dfsph));
  EXPECT_EQ(state.sim.frame(), frame + 1);
  EXPECT_GT(state.sim.time(), time);
  // One step on from where it was, not from the rebuilt scene at rest.
  EXPECT_LT((centre_of_mass(state.sim.particles()) - before).norm(), 0.2 * (before - start).norm());
  EXPECT_GT(next.kinetic_energy, 0.5 * energy);
}

TEST_F(CommandHandler, StepNeedsPauseAndIsDeferred) {
  v1::Command step = command();
  step.mutable_step()->set_count(10);
  auto out = handle_command(step, state);
  EXPECT_EQ(out.reply.code(), v1::BAD_STATE);
  v1::Command pause = command();
  pause.mutable_pause();
  EXPECT_TRUE(handle_command(pause, state).changed);
  out = handle_command(step, state);
  EXPECT_TRUE(out.deferred);
  EXPECT_EQ(state.steps_remaining, 10u);
  step.mutable_step()->set_count(0);
  state.steps_remaining = 0;
  EXPECT_EQ(handle_command(step, state).reply.code(), v1::BAD_PARAMETER);
}

TEST_F(CommandHandler, UnknownCommandAndVersionMismatch) {
  EXPECT_EQ(handle_command(command(), state).reply.code(), v1::UNKNOWN_COMMAND);
  v1::Command old = command();
  old.set_protocol_version(net::kProtocolVersion + 1);
  old.mutable_get_state();
  EXPECT_EQ(handle_command(old, state).reply.code(), v1::VERSION_MISMATCH);
}

TEST_F(CommandHandler, LoadSceneRefusesBadJsonAndAcceptsGood) {
  v1::Command load = command();
  load.mutable_load_scene()->set_json("{ this is not json");
  auto out = handle_command(load, state);
  EXPECT_EQ(out.reply.code(), v1::BAD_SCENE);
  EXPECT_FALSE(out.reply.error().empty());
  EXPECT_EQ(state.sim.scene().name, small_scene().name);

  load.mutable_load_scene()->set_json(
      R"({"name": "drop", "spheres": [{"centre": [0, 0, 0], "radius": 0.15}],
          "parameters": {"particle_count": 400, "viscosity": 1}})");
  out = handle_command(load, state);
  ASSERT_TRUE(out.reply.ok()) << out.reply.error();
  EXPECT_EQ(out.reply.state().scene_name(), "drop");
  EXPECT_EQ(value(out.reply.state(), "viscosity"), 1);

  load.mutable_load_scene()->set_json(
      R"({"name": "big", "spheres": [{"centre": [0, 0, 0], "radius": 0.15}],
          "parameters": {"particle_count": 9000}})");
  EXPECT_EQ(handle_command(load, state).reply.code(), v1::RESOURCE_LIMIT);
  EXPECT_EQ(state.sim.scene().name, "drop");
}

}  // namespace
}  // namespace sph::server
