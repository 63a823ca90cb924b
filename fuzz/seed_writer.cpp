// Writes the seed corpus for the fuzz targets: one file per well-formed or typically-broken input,
// so the fuzzers start from every command kind, every scene shape and every frame type instead of
// having to discover protobuf field tags by chance. Run from the repository root:
//   build/tests/fuzz/fuzz_seed_writer fuzz/corpus
// The output is committed; rerun it when the protocol grows a command.
#include <filesystem>
#include <fstream>
#include <iostream>
#include <string>
#include <vector>

#include "wire_encode.h"
#include "scene_loader.h"
#include "topics.h"

namespace {

namespace fs = std::filesystem;
using sph::v1::Command;

void write(const fs::path& dir, const std::string& name, const std::string& bytes) {
  fs::create_directories(dir);
  std::ofstream(dir / name, std::ios::binary) << bytes;
}

Command command(std::uint64_t id) {
  Command c;
  c.set_protocol_version(sph::net::kProtocolVersion);
  c.set_request_id(id);
  return c;
}

void command_seeds(const fs::path& dir, const std::vector<std::string>& scenes) {
  std::uint64_t id = 1;
  auto put = [&](const std::string& name, const Command& c) {
    write(dir, name, c.SerializeAsString());
  };
  Command c = command(id++);
  c.mutable_get_state();
  put("get_state", c);
  c = command(id++);
  (*c.mutable_set()->mutable_values())["viscosity"] = 0.8;
  (*c.mutable_set()->mutable_values())["surface_tension"] = 0.1;
  put("set_two", c);
  c = command(id++);
  (*c.mutable_set()->mutable_values())["particle_count"] = 1500;
  (*c.mutable_set()->mutable_values())["support_ratio"] = 2.5;
  put("set_restart_values", c);
  c = command(id++);
  (*c.mutable_set()->mutable_values())["time_step"] = 0.05;
  (*c.mutable_set()->mutable_values())["stiffness"] = 1e5;
  (*c.mutable_set()->mutable_values())["rotation_speed"] = 3;
  put("set_stiff_fast", c);
  c = command(id++);
  (*c.mutable_set()->mutable_values())["no_such_parameter"] = 1;
  put("set_unknown", c);
  c = command(id++);
  (*c.mutable_set()->mutable_values())["gravity"] = std::numeric_limits<double>::quiet_NaN();
  put("set_nan", c);
  c = command(id++);
  (*c.mutable_set()->mutable_values())["particle_count"] = 1e9;
  put("set_too_many", c);
  c = command(id++);
  c.mutable_restart();
  put("restart", c);
  c = command(id++);
  c.mutable_pause();
  put("pause", c);
  c = command(id++);
  c.mutable_resume();
  put("resume", c);
  c = command(id++);
  c.mutable_step()->set_count(3);
  put("step_3", c);
  c = command(id++);
  c.mutable_step()->set_count(0);
  put("step_0", c);
  for (std::size_t i = 0; i < scenes.size(); ++i) {
    c = command(id++);
    c.mutable_load_scene()->set_json(scenes[i]);
    put("load_json_" + std::to_string(i), c);
  }
  c = command(id++);
  sph::SceneDesc small = sph::default_scene();
  small.params.particle_count = 800;
  sph::scene_to_message(small, *c.mutable_load_scene()->mutable_scene());
  put("load_message", c);
  c = command(id++);
  c.mutable_load_scene()->set_json("{\"name\": \"broken\", \"blocks\": [{\"min\": [0]}]}");
  put("load_bad_json", c);
  c = command(id++);
  c.mutable_load_scene();
  put("load_empty", c);
  c = command(id++);
  put("no_kind", c);
  c = command(id++);
  c.set_protocol_version(99);
  c.mutable_get_state();
  put("wrong_version", c);
  write(dir, "not_protobuf", "\xff\xff\xff\xff garbage");
}

void scene_seeds(const fs::path& dir, const std::vector<std::string>& scenes) {
  for (std::size_t i = 0; i < scenes.size(); ++i)
    write(dir, "shipped_" + std::to_string(i), scenes[i]);
  write(dir, "minimal", "{\"blocks\": [{\"min\": [-0.4, -0.5, -0.4], \"max\": [0, 0, 0.4]}]}");
  write(dir, "sphere",
        "{\"spheres\": [{\"centre\": [0, 0, 0], \"radius\": 0.2, \"velocity\": [1, 0, 0]}],"
        " \"parameters\": {\"gravity\": 0, \"particle_count\": 2000}}");
  write(dir, "box",
        "{\"box\": {\"size\": [2, 1, 0.5], \"rotation_axis\": [0, 1, 0]},"
        " \"blocks\": [{\"min\": [-1, -0.5, -0.25], \"max\": [0, 0, 0.25]}]}");
  write(dir, "outside", "{\"blocks\": [{\"min\": [2, 2, 2], \"max\": [3, 3, 3]}]}");
  write(dir, "unknown_field", "{\"colour\": \"blue\", \"blocks\": []}");
  write(dir, "bad_parameter",
        "{\"blocks\": [{\"min\": [0,0,0], \"max\": [0.1,0.1,0.1]}],"
        " \"parameters\": {\"viscosity\": -1}}");
  write(dir, "truncated", "{\"blocks\": [{\"min\": [0, 0");
  write(dir, "empty", "");
}

void frame_seeds(const fs::path& dir) {
  // The first byte picks the topic (see frame_fuzz.cpp): 0 particles, 1 mesh, 2 state.
  sph::v1::ParticleFrame particles;
  particles.set_protocol_version(sph::net::kProtocolVersion);
  particles.set_particle_count(2);
  const std::vector<float> xyz{0, 0, 0, 0.1f, 0.2f, 0.3f}, speed{1, 2};
  particles.set_positions(sph::net::pack_floats(xyz));
  particles.set_speed(sph::net::pack_floats(speed));
  write(dir, "particles", std::string(1, '\0') + particles.SerializeAsString());
  particles.set_particle_count(1000);  // counts that do not match the arrays
  write(dir, "particles_bad_count", std::string(1, '\0') + particles.SerializeAsString());

  sph::SurfaceMesh mesh;
  mesh.vertices = {0, 0, 0, 1, 0, 0, 0, 1, 0};
  mesh.normals = {0, 0, 1, 0, 0, 1, 0, 0, 1};
  mesh.indices = {0, 1, 2};
  sph::v1::MeshFrame mesh_frame;
  sph::net::fill_mesh(mesh, mesh_frame);
  write(dir, "mesh", std::string(1, '\1') + mesh_frame.SerializeAsString());
  mesh.indices = {0, 1, 7};  // an index beyond the vertices
  sph::net::fill_mesh(mesh, mesh_frame);
  write(dir, "mesh_bad_index", std::string(1, '\1') + mesh_frame.SerializeAsString());

  sph::v1::State state;
  state.set_protocol_version(sph::net::kProtocolVersion);
  state.set_revision(7);
  sph::Parameters params;
  sph::net::fill_parameters(params, params, sph::server::ServerParameters{}, state);
  write(dir, "state", std::string(1, '\2') + state.SerializeAsString());
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 3) {
    std::cerr << "usage: fuzz_seed_writer CORPUS_DIR SCENES_DIR\n";
    return 2;
  }
  const fs::path corpus = argv[1];
  std::vector<std::string> scenes;
  std::vector<fs::path> files;
  for (const auto& entry : fs::directory_iterator(argv[2]))
    if (entry.path().extension() == ".json") files.push_back(entry.path());
  std::sort(files.begin(), files.end());
  for (const auto& file : files) {
    std::ifstream in(file, std::ios::binary);
    scenes.emplace_back(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  }
  command_seeds(corpus / "command", scenes);
  scene_seeds(corpus / "scene_json", scenes);
  frame_seeds(corpus / "frame");
  std::cout << "wrote seeds for " << scenes.size() << " shipped scenes into " << corpus.string()
            << "\n";
  return 0;
}
