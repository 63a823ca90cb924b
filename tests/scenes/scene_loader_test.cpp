// Scene files: every shipped scene loads; bad scenes are refused with a message naming the field.
#include <gtest/gtest.h>

#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>

#include "scene.pb.h"
#include "scene_loader.h"
#include "sph/simulation.h"

namespace {

std::string error_of(const std::string& json) {
  try {
    sph::scene_from_json(json);
  } catch (const sph::SceneError& e) {
    return e.what();
  }
  return "";
}

const char* kBlock = R"("blocks": [{"min": [-0.5, -0.5, -0.5], "max": [0, 0, 0]}])";

std::string scene_with(const std::string& extra) {
  return std::string("{\"name\": \"t\", ") + kBlock + (extra.empty() ? "" : ", " + extra) + "}";
}

TEST(SceneFiles, EveryShippedSceneLoads) {
  int count = 0;
  for (const auto& entry : std::filesystem::directory_iterator(SPH_SCENES_DIR)) {
    if (entry.path().extension() != ".json") continue;
    SCOPED_TRACE(entry.path().string());
    sph::SceneDesc scene;
    ASSERT_NO_THROW(scene = sph::load_scene_file(entry.path().string()));
    EXPECT_EQ(scene.name, entry.path().stem().string());
    EXPECT_FALSE(scene.blocks.empty() && scene.spheres.empty());
    ++count;
  }
  EXPECT_GE(count, 4);  // dam break, drop into pool, still water, droplet at least
}

// scenes/dam_break.json is the scene a user gets without a file (sph/scene.h: builtin_scene()),
// written out: the same tank, fluid and value of every parameter.
TEST(SceneFiles, TheShippedDamBreakIsTheBuiltInScene) {
  const auto file = sph::load_scene_file(std::string(SPH_SCENES_DIR) + "/dam_break.json");
  const sph::SceneDesc built_in = sph::builtin_scene();
  EXPECT_EQ(file.name, built_in.name);
  EXPECT_EQ(file.box_size, built_in.box_size);
  EXPECT_EQ(file.rotation_axis, built_in.rotation_axis);
  ASSERT_EQ(file.blocks.size(), built_in.blocks.size());
  for (std::size_t i = 0; i < file.blocks.size(); ++i) {
    EXPECT_EQ(file.blocks[i].min, built_in.blocks[i].min);
    EXPECT_EQ(file.blocks[i].max, built_in.blocks[i].max);
    EXPECT_EQ(file.blocks[i].velocity, built_in.blocks[i].velocity);
  }
  EXPECT_TRUE(file.spheres.empty() && file.bodies.empty());
  for (const auto& info : sph::parameter_table())
    EXPECT_EQ(file.params.*(info.field), built_in.params.*(info.field)) << info.name;
}

TEST(SceneFiles, ShippedObstacleScenesHaveTheirBodies) {
  const auto box = sph::load_scene_file(std::string(SPH_SCENES_DIR) + "/dam_break_obstacle.json");
  ASSERT_EQ(box.bodies.size(), 1u);
  EXPECT_EQ(box.bodies[0].shape, sph::BodyShape::box);
  const auto mesh =
      sph::load_scene_file(std::string(SPH_SCENES_DIR) + "/dam_break_mesh_obstacle.json");
  ASSERT_EQ(mesh.bodies.size(), 1u);
  ASSERT_TRUE(mesh.bodies[0].mesh);
  EXPECT_EQ(mesh.bodies[0].mesh->triangles.size(), 256u);  // scenes/meshes/torus.stl
}

// The shipped scenes of flowing water run as the built-in scene does, DFSPH with no-slip walls
// (README, "Scenes and parameters": 1.5-3.1 times quicker than Müller's solver on each); the
// column at rest and the droplet keep Müller's solver (the 0.6 m column at d = 20 mm moves at
// 0.13-0.18 m/s under DFSPH, and DFSPH's density solve diverges at the droplet's support ratio 3).
TEST(SceneFiles, ShippedFlowScenesRunDfsphWithNoSlipWalls) {
  for (const char* name :
       {"dam_break", "dam_break_obstacle", "dam_break_mesh_obstacle", "stirred_pool",
        "floating_box_rotating_tank", "rotating_tank", "drop_into_pool"}) {
    SCOPED_TRACE(name);
    const auto scene = sph::load_scene_file(std::string(SPH_SCENES_DIR) + "/" + name + ".json");
    EXPECT_EQ(sph::solver_of(scene.params), sph::Solver::dfsph);
    EXPECT_EQ(scene.params.wall_slip, 0.0);
  }
  for (const char* name : {"still_water", "droplet"}) {
    SCOPED_TRACE(name);
    const auto scene = sph::load_scene_file(std::string(SPH_SCENES_DIR) + "/" + name + ".json");
    EXPECT_EQ(sph::solver_of(scene.params), sph::Solver::mueller2003);
  }
}

// The moving-body scenes (docs/design.md, "Solid bodies"): their bodies as written, and a short
// run at a tenth of their particles: the floating box stays afloat in the turning tank, the
// stirred sphere moves, and no fluid particle is ever inside a body.
TEST(SceneFiles, ShippedMovingBodyScenesRun) {
  auto tank =
      sph::load_scene_file(std::string(SPH_SCENES_DIR) + "/floating_box_rotating_tank.json");
  ASSERT_EQ(tank.bodies.size(), 1u);
  EXPECT_EQ(tank.bodies[0].kind, sph::BodyKind::dynamic);
  EXPECT_FLOAT_EQ(tank.bodies[0].density.value_or(0), 500.0f);
  EXPECT_GT(tank.params.rotation_speed, 0);
  auto pool = sph::load_scene_file(std::string(SPH_SCENES_DIR) + "/stirred_pool.json");
  ASSERT_EQ(pool.bodies.size(), 1u);
  EXPECT_EQ(pool.bodies[0].kind, sph::BodyKind::kinematic);
  EXPECT_GT(pool.bodies[0].velocity.norm(), 0.5f);
  for (auto* scene : {&tank, &pool}) {
    SCOPED_TRACE(scene->name);
    scene->params.particle_count = 2000;
    sph::Simulation sim(*scene);
    const Eigen::Vector3f start = sim.bodies()[0].position;
    while (sim.time() < 0.3) ASSERT_EQ(sim.step().body_inside, 0);
    const sph::BodyState body = sim.bodies()[0];
    EXPECT_GT((body.position - start).norm(), 0.01f);
    EXPECT_LT(body.position.cwiseAbs().maxCoeff(), 0.5f);
    if (scene == &tank) {
      EXPECT_GT(body.position.y(), -0.3f);  // afloat, not sunk
    }
  }
}

TEST(SceneFiles, ParametersAndDefaults) {
  auto scene = sph::scene_from_json(scene_with(R"("parameters": {"viscosity": 2.5})"));
  EXPECT_DOUBLE_EQ(scene.params.viscosity, 2.5);
  EXPECT_DOUBLE_EQ(scene.params.stiffness, sph::Parameters{}.stiffness);
  EXPECT_FLOAT_EQ(scene.box_size.x(), 1.0f);
  EXPECT_FLOAT_EQ(scene.rotation_axis.z(), 1.0f);
}

TEST(SceneFiles, SwitchesMayBeWrittenAsBooleans) {
  auto scene = sph::scene_from_json(scene_with(R"("parameters": {"adaptive_time_step": false})"));
  EXPECT_DOUBLE_EQ(scene.params.adaptive_time_step, 0.0);
}

TEST(SceneFiles, ServerParametersGoToTheServerTable) {
  sph::server::ServerParameters server;
  auto scene = sph::scene_from_json(
      scene_with(R"("parameters": {"mesh_rate": 4, "viscosity": 2.5})"), &server);
  EXPECT_DOUBLE_EQ(server.mesh_rate, 4);
  EXPECT_DOUBLE_EQ(server.mesh_spacing, sph::server::ServerParameters{}.mesh_spacing);
  EXPECT_DOUBLE_EQ(scene.params.viscosity, 2.5);
  // Without a server table to fill, the value is still checked.
  EXPECT_NO_THROW(sph::scene_from_json(scene_with(R"("parameters": {"mesh_rate": 4})")));
  const auto error = error_of(scene_with(R"("parameters": {"mesh_spacing": 50})"));
  EXPECT_NE(error.find("parameters.mesh_spacing"), std::string::npos) << error;
  EXPECT_NE(error.find("server parameter"), std::string::npos) << error;
}

TEST(SceneFiles, UnknownFieldIsNamed) {
  EXPECT_NE(error_of(scene_with(R"("colour": "blue")")).find("colour"), std::string::npos);
}

TEST(SceneFiles, UnknownParameterIsNamed) {
  auto error = error_of(scene_with(R"("parameters": {"viscosty": 1})"));
  EXPECT_NE(error.find("parameters.viscosty"), std::string::npos) << error;
  EXPECT_NE(error.find("unknown parameter"), std::string::npos) << error;
}

TEST(SceneFiles, WrongTypeIsNamed) {
  auto error = error_of(scene_with(R"("parameters": {"viscosity": "thick"})"));
  EXPECT_NE(error.find("parameters.viscosity: expected a number"), std::string::npos) << error;
  error = error_of(R"({"name": 5, "blocks": []})");
  EXPECT_NE(error.find("name"), std::string::npos) << error;
}

TEST(SceneFiles, OutOfRangeNamesFieldAndRange) {
  auto error = error_of(scene_with(R"("parameters": {"restitution": 3})"));
  EXPECT_NE(error.find("parameters.restitution"), std::string::npos) << error;
  EXPECT_NE(error.find("[0, 1]"), std::string::npos) << error;
  error = error_of(scene_with(R"("parameters": {"adaptive_time_step": 0.5})"));
  EXPECT_NE(error.find("0 or 1"), std::string::npos) << error;
  error = error_of(scene_with(R"("parameters": [1, 2])"));
  EXPECT_NE(error.find("parameters: expected an object"), std::string::npos) << error;
}

TEST(SceneFiles, GeometryErrors) {
  EXPECT_NE(error_of(R"({"blocks": [{"min": [0, 0], "max": [1, 1, 1]}]})").find("blocks[0].min"),
            std::string::npos);
  EXPECT_NE(
      error_of(R"({"blocks": [{"min": [0, 0, 0], "max": [0.4, -0.1, 0.4]}]})").find("must exceed"),
      std::string::npos);
  EXPECT_NE(error_of(R"({"blocks": [{"min": [0, 0, 0], "max": [0.9, 0.1, 0.1]}]})")
                .find("outside the box"),
            std::string::npos);
  EXPECT_NE(
      error_of(R"({"spheres": [{"centre": [0, 0, 0], "radius": -1}]})").find("spheres[0].radius"),
      std::string::npos);
  EXPECT_NE(error_of(R"({"box": {"size": [1, 0, 1]}, "blocks": []})").find("box.size"),
            std::string::npos);
  EXPECT_NE(error_of(R"({"name": "empty"})").find("no fluid"), std::string::npos);
  EXPECT_NE(error_of("{not json").find("does not parse"), std::string::npos);
}

TEST(SceneFiles, MissingFileSaysWhich) {
  try {
    sph::load_scene_file("/nonexistent/scene.json");
    FAIL();
  } catch (const sph::SceneError& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/scene.json"), std::string::npos);
  }
}

TEST(SceneFiles, RoundTripThroughJson) {
  auto scene = sph::load_scene_file(std::string(SPH_SCENES_DIR) + "/drop_into_pool.json");
  auto again = sph::scene_from_json(sph::scene_to_json(scene));
  EXPECT_EQ(again.name, scene.name);
  ASSERT_EQ(again.spheres.size(), 1u);
  EXPECT_FLOAT_EQ(again.spheres[0].radius, scene.spheres[0].radius);
  EXPECT_DOUBLE_EQ(again.params.particle_count, scene.params.particle_count);
}

// Solid bodies (docs/design.md, "Solid bodies"): each shape read with its pose, and every bad
// body refused with the field named.
class SceneBodies : public ::testing::Test {
 protected:
  std::filesystem::path dir =
      std::filesystem::temp_directory_path() / ("sph_scene_bodies_" + std::to_string(::getpid()));
  void SetUp() override { std::filesystem::create_directories(dir / "meshes"); }
  void TearDown() override { std::filesystem::remove_all(dir); }
  std::string write(const std::string& name, const std::string& text) {
    std::ofstream(dir / name, std::ios::binary) << text;
    return (dir / name).string();
  }
  // A closed tetrahedron, and one with a face missing.
  void write_meshes() {
    const std::string v = "v 0 0 0\nv 0.1 0 0\nv 0 0.1 0\nv 0 0 0.1\n";
    write("meshes/tetra.obj", v + "f 1 3 2\nf 1 2 4\nf 1 4 3\nf 2 3 4\n");
    write("meshes/open.obj", v + "f 1 3 2\nf 1 2 4\nf 1 4 3\n");
    write("meshes/flat.obj", "v 0 0 0\nv 1 0 0\nv 2 0 0\nf 1 2 3\n");
    write("meshes/notes.stl", "these are not triangles\n");
  }
  std::string scene_file(const std::string& bodies) {
    return write("scene.json", std::string("{\"name\": \"scene\", ") + kBlock + ", \"bodies\": [" +
                                   bodies + "]}");
  }
  std::string file_error(const std::string& bodies) {
    try {
      sph::load_scene_file(scene_file(bodies));
    } catch (const sph::SceneError& e) {
      return e.what();
    }
    return "";
  }
};

TEST_F(SceneBodies, ShapesAndPoses) {
  write_meshes();
  const sph::SceneDesc scene = sph::load_scene_file(scene_file(R"(
      {"shape": "box", "half_extents": [0.1, 0.05, 0.1], "position": [0.2, -0.3, 0],
       "axis": [0, 0, 1], "angle_degrees": 90},
      {"shape": "sphere", "radius": 0.1, "scale": 1.5},
      {"shape": "capsule", "radius": 0.05, "half_length": 0.1, "kind": "static"},
      {"shape": "mesh", "mesh": "meshes/tetra.obj", "position": [0.1, 0.1, 0.1]})"));
  ASSERT_EQ(scene.bodies.size(), 4u);
  const sph::BodyDesc& box = scene.bodies[0];
  EXPECT_EQ(box.shape, sph::BodyShape::box);
  EXPECT_EQ(box.kind, sph::BodyKind::fixed);
  EXPECT_TRUE(box.half_extents.isApprox(Eigen::Vector3f(0.1f, 0.05f, 0.1f)));
  EXPECT_TRUE(box.position.isApprox(Eigen::Vector3f(0.2f, -0.3f, 0)));
  // 90 degrees about z takes x to y.
  EXPECT_TRUE(
      (box.orientation * Eigen::Vector3f::UnitX()).isApprox(Eigen::Vector3f::UnitY(), 1e-5f));
  EXPECT_FLOAT_EQ(scene.bodies[1].scale, 1.5f);
  EXPECT_FLOAT_EQ(scene.bodies[1].radius, 0.1f);
  EXPECT_FLOAT_EQ(scene.bodies[2].half_length, 0.1f);
  const sph::BodyDesc& mesh = scene.bodies[3];
  ASSERT_TRUE(mesh.mesh);
  EXPECT_EQ(mesh.mesh->triangles.size(), 4u);
  EXPECT_EQ(std::filesystem::path(mesh.mesh_path), dir / "meshes/tetra.obj");
  // And back through the wire form.
  const sph::SceneDesc again = sph::scene_from_json(sph::scene_to_json(scene));
  ASSERT_EQ(again.bodies.size(), 4u);
  EXPECT_TRUE(again.bodies[0].orientation.isApprox(box.orientation, 1e-5f));
  EXPECT_EQ(again.bodies[3].mesh->triangles.size(), 4u);
}

TEST_F(SceneBodies, BadBodiesNameTheField) {
  write_meshes();
  const auto expect = [&](const std::string& bodies, const std::string& says) {
    const std::string e = file_error(bodies);
    EXPECT_NE(e.find(says), std::string::npos) << bodies << " -> " << e;
  };
  expect(R"({"radius": 0.1})", "bodies[0].shape: missing");
  expect(R"({"shape": "cone"})", "bodies[0].shape: unknown shape 'cone'");
  expect(R"({"shape": "sphere"})", "bodies[0].radius: missing");
  expect(R"({"shape": "sphere", "radius": 0})", "bodies[0].radius: must be a finite number > 0");
  expect(R"({"shape": "sphere", "radius": -0.1})", "bodies[0].radius");
  expect(R"({"shape": "sphere", "radius": "NaN"})", "bodies[0].radius: must be a finite");
  expect(R"({"shape": "capsule", "radius": 0.1, "half_length": "NaN"})", "bodies[0].half_length");
  expect(R"({"shape": "box", "half_extents": [0.1, 0, 0.1]})", "bodies[0].half_extents");
  expect(R"({"shape": "box", "half_extents": [0.1, 0.1]})", "bodies[0].half_extents: expected 3");
  expect(R"({"shape": "box", "half_extents": [0.1, 0.1, 0.1], "radius": 0.1})",
         "bodies[0].radius: a box has no radius");
  expect(R"({"shape": "sphere", "radius": 0.1, "scale": 0})", "bodies[0].scale");
  expect(R"({"shape": "sphere", "radius": 0.1, "density": 0})", "bodies[0].density");
  expect(R"({"shape": "sphere", "radius": 0.1, "density": "NaN"})", "bodies[0].density");
  expect(R"({"shape": "sphere", "radius": 0.1, "axis": [0, 0, 0], "angle_degrees": 10})",
         "bodies[0].axis");
  expect(R"({"shape": "sphere", "radius": 0.1, "position": [0.45, 0, 0]})",
         "bodies[0]: the sphere at [0.45, 0, 0] reaches outside the box");
  expect(R"({"shape": "box", "half_extents": [0.1, 0.1, 0.1]},
            {"shape": "box", "half_extents": [0.1, 0.1, 0.1], "position": [0, -0.45, 0]})",
         "bodies[1]: the box");
  expect(R"({"shape": "sphere", "radius": 0.1, "kind": "dynamic"})",
         "bodies[0].density: a dynamic body needs a density");
  expect(R"({"shape": "sphere", "radius": 0.1, "kind": "kinematic", "velocity": [1, 0]})",
         "bodies[0].velocity");
  expect(R"({"shape": "sphere", "radius": 0.1, "kind": "floating"})", "bodies[0].kind: unknown");
  expect(R"({"shape": "mesh"})", "bodies[0].mesh: missing");
  expect(R"({"shape": "mesh", "mesh": "meshes/none.stl"})", "bodies[0].mesh:");
  expect(R"({"shape": "mesh", "mesh": "meshes/none.stl"})", "cannot open the mesh file");
  expect(R"({"shape": "mesh", "mesh": "meshes/open.obj"})", "not closed");
  expect(R"({"shape": "mesh", "mesh": "meshes/flat.obj"})", "no triangles");
  expect(R"({"shape": "mesh", "mesh": "meshes/notes.stl"})", "not an STL file");
  expect(R"({"shape": "mesh", "mesh": "scene.json"})", "not a mesh file");
  expect(R"({"shape": "mesh", "mesh": "meshes/tetra.obj", "scale": 20})", "outside the box");
}

}  // namespace
