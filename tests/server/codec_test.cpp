#include "wire_encode.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>

namespace sph::net {
namespace {

TEST(Codec, FloatsRoundTripAndSizeIsChecked) {
  const std::vector<float> in{1.5f, -2.25f, 3e-7f, 0.f, 1e30f, -0.f};
  const std::string bytes = pack_floats(in);
  EXPECT_EQ(bytes.size(), in.size() * 4);
  std::vector<float> out;
  ASSERT_TRUE(unpack_floats(bytes, out));
  EXPECT_EQ(out, in);
  EXPECT_TRUE(unpack_floats(bytes, out, in.size()));
  EXPECT_FALSE(unpack_floats(bytes, out, in.size() + 1));
  EXPECT_TRUE(out.empty());
  EXPECT_FALSE(unpack_floats(bytes.substr(1), out));
}

TEST(Codec, ParticleFrameChecksCountsAndFiniteness) {
  v1::ParticleFrame f;
  f.set_particle_count(2);
  const std::vector<float> xyz{0, 1, 2, 3, 4, 5};
  f.set_positions(pack_floats(xyz));
  EXPECT_FALSE(check_particle_frame(f));
  f.set_particle_count(3);
  EXPECT_TRUE(check_particle_frame(f));
  f.set_particle_count(2);
  f.set_speed(pack_floats(std::vector<float>{1.f}));
  EXPECT_TRUE(check_particle_frame(f));
  f.clear_speed();
  std::vector<float> bad = xyz;
  bad[4] = std::numeric_limits<float>::quiet_NaN();
  f.set_positions(pack_floats(bad));
  auto err = check_particle_frame(f);
  ASSERT_TRUE(err);
  EXPECT_NE(err->find("non-finite"), std::string::npos);
}

TEST(Codec, MeshRoundTripAndIndexCheck) {
  SurfaceMesh mesh;
  mesh.vertices = {0, 0, 0, 1, 0, 0, 0, 1, 0};
  mesh.normals = {0, 0, 1, 0, 0, 1, 0, 0, 1};
  mesh.indices = {0, 1, 2};
  v1::MeshFrame frame;
  fill_mesh(mesh, frame);
  EXPECT_EQ(frame.vertex_count(), 3u);
  EXPECT_EQ(frame.triangle_count(), 1u);
  SurfaceMesh back;
  ASSERT_TRUE(decode_mesh(frame, back));
  EXPECT_EQ(back.vertices, mesh.vertices);
  EXPECT_EQ(back.normals, mesh.normals);
  EXPECT_EQ(back.indices, mesh.indices);
  mesh.indices[2] = 3;  // beyond the vertex count
  fill_mesh(mesh, frame);
  EXPECT_TRUE(check_mesh_frame(frame));
  EXPECT_FALSE(decode_mesh(frame, back));
}

TEST(Codec, StateShowsPendingRestartValuesAndRoundTrips) {
  Parameters in_effect;
  Parameters requested = in_effect;
  requested.particle_count = 1234;  // needs restart
  requested.viscosity = 2.5;        // live
  server::ServerParameters server;
  server.mesh_rate = 7;
  v1::State state;
  fill_parameters(requested, in_effect, server, state);
  // Both tables, the simulation's first.
  ASSERT_EQ(state.parameters_size(),
            static_cast<int>(parameter_table().size() + server::server_parameter_table().size()));
  EXPECT_EQ(state.parameters(0).name(), parameter_table()[0].name);
  const v1::ParameterState* rate = find_parameter(state, "mesh_rate");
  ASSERT_NE(rate, nullptr);
  EXPECT_EQ(rate->value(), 7);
  EXPECT_EQ(rate->unit(), "Hz");
  EXPECT_FALSE(rate->needs_restart());
  const v1::ParameterState* count = find_parameter(state, "particle_count");
  ASSERT_NE(count, nullptr);
  EXPECT_TRUE(count->needs_restart());
  EXPECT_EQ(count->value(), in_effect.particle_count);
  EXPECT_TRUE(count->has_pending());
  EXPECT_EQ(count->pending_value(), 1234);
  const v1::ParameterState* mu = find_parameter(state, "viscosity");
  ASSERT_NE(mu, nullptr);
  EXPECT_EQ(mu->value(), 2.5);
  EXPECT_FALSE(mu->has_pending());
  EXPECT_EQ(mu->unit(), "Pa s");
  EXPECT_EQ(parameters_in_effect(state).particle_count, in_effect.particle_count);
  EXPECT_EQ(parameters_requested(state).particle_count, 1234);
  EXPECT_EQ(parameters_requested(state).viscosity, 2.5);
  EXPECT_EQ(find_parameter(state, "no_such"), nullptr);
}

// Which pressure solver a parameter acts in (ParameterEntry::solvers) reaches the wire, as names of
// the `solver` choice, and survives serialisation; parameters of every solver name none.
TEST(Codec, StateSaysWhichSolverAParameterActsIn) {
  v1::State built;
  fill_parameters(Parameters{}, Parameters{}, server::ServerParameters{}, built);
  v1::State state;
  ASSERT_TRUE(state.ParseFromString(built.SerializeAsString()));
  using Names = std::vector<std::string>;
  const auto solvers = [&](const char* name) {
    const v1::ParameterState* p = find_parameter(state, name);
    EXPECT_NE(p, nullptr) << name;
    return p ? Names(p->solvers().begin(), p->solvers().end()) : Names{"missing"};
  };
  EXPECT_EQ(solvers("stiffness"), Names{"mueller2003"});
  EXPECT_EQ(solvers("clamp_negative_pressure"), Names{"mueller2003"});
  EXPECT_EQ(solvers("dfsph_density_tolerance"), Names{"dfsph"});
  EXPECT_EQ(solvers("dfsph_divergence_tolerance"), Names{"dfsph"});
  EXPECT_EQ(solvers("dfsph_max_iterations"), Names{"dfsph"});
  for (const char* every : {"viscosity", "time_step", "surface_tension", "solver", "mesh_rate"})
    EXPECT_EQ(solvers(every), Names{}) << every;
  // Every name given is one the solver choice offers.
  const v1::ParameterState* choice = find_parameter(state, "solver");
  ASSERT_NE(choice, nullptr);
  const Names offered(choice->choices().begin(), choice->choices().end());
  for (const v1::ParameterState& p : state.parameters())
    for (const std::string& name : p.solvers())
      EXPECT_NE(std::find(offered.begin(), offered.end(), name), offered.end())
          << p.name() << ": " << name;
}

// apply_values over both tables (server/server_parameters.h).
std::optional<std::string> apply_values(const std::map<std::string, double>& values,
                                        Parameters& p) {
  server::ServerParameters unused;
  return server::apply_values(values, p, unused);
}

TEST(Codec, ApplyValuesIsAllOrNothing) {
  Parameters p;
  const Parameters before = p;
  auto err = apply_values(std::map<std::string, double>{{"viscosity", 3}, {"zzz_unknown", 1}}, p);
  ASSERT_TRUE(err);
  EXPECT_NE(err->find("zzz_unknown"), std::string::npos);
  EXPECT_EQ(p.viscosity, before.viscosity);
  err = apply_values(std::map<std::string, double>{{"stiffness", 5000}, {"viscosity", -1}}, p);
  ASSERT_TRUE(err);
  EXPECT_NE(err->find("viscosity"), std::string::npos);
  EXPECT_EQ(p.stiffness, before.stiffness);
  err = apply_values(std::map<std::string, double>{{"gravity", std::nan("")}}, p);
  ASSERT_TRUE(err);
  EXPECT_FALSE(
      apply_values(std::map<std::string, double>{{"stiffness", 5000}, {"viscosity", 1}}, p));
  EXPECT_EQ(p.stiffness, 5000);
  EXPECT_EQ(p.viscosity, 1);
  EXPECT_TRUE(apply_values(std::map<std::string, double>{}, p));
}

TEST(Codec, ApplyValuesSetsBothTablesAndNamesTheTable) {
  Parameters p;
  server::ServerParameters s;
  EXPECT_FALSE(server::apply_values({{"mesh_rate", 5}, {"viscosity", 2}}, p, s));
  EXPECT_EQ(s.mesh_rate, 5);
  EXPECT_EQ(p.viscosity, 2);
  // A bad server value changes neither table and says whose it is.
  auto err = server::apply_values({{"mesh_spacing", 9}, {"viscosity", 3}}, p, s);
  ASSERT_TRUE(err);
  EXPECT_NE(err->find("mesh_spacing"), std::string::npos) << *err;
  EXPECT_NE(err->find("server parameter"), std::string::npos) << *err;
  EXPECT_EQ(p.viscosity, 2);
  EXPECT_EQ(s.mesh_spacing, server::ServerParameters{}.mesh_spacing);
  err = server::apply_values({{"viscosity", -3}}, p, s);
  ASSERT_TRUE(err);
  EXPECT_NE(err->find("simulation parameter"), std::string::npos) << *err;
  // An unknown name lists both tables' names.
  err = server::apply_values({{"zzz_unknown", 1}}, p, s);
  ASSERT_TRUE(err);
  EXPECT_NE(err->find("viscosity"), std::string::npos) << *err;
  EXPECT_NE(err->find("mesh_rate"), std::string::npos) << *err;
  // Only the server's table holds the mesh values.
  EXPECT_EQ(sph::find_parameter("mesh_rate"), nullptr);
  EXPECT_NE(server::find_server_parameter("mesh_rate"), nullptr);
}

TEST(Codec, StatsListOnlyStagesThatRan) {
  StepStats s;
  s.wall_ms = 4;
  s.substeps = 3;
  s.stage_ran[static_cast<int>(Stage::density)] = true;
  s.stage_ms[static_cast<int>(Stage::density)] = 1.5;
  v1::StepStats out;
  fill_stats(s, out);
  EXPECT_EQ(out.update_ms(), 4);
  EXPECT_EQ(out.substeps(), 3u);
  ASSERT_EQ(out.stage_ms().size(), 1u);
  EXPECT_EQ(out.stage_ms().at(std::string(to_string(Stage::density))), 1.5);
}

}  // namespace
}  // namespace sph::net
