// Scene files: every shipped scene loads; bad scenes are refused with a message naming the field.
#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include "scene.pb.h"
#include "scene_loader.h"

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

}  // namespace
