// Scene files and inline scenes: JSON (protobuf's JSON mapping of sph.v1.Scene) or a Scene
// message, checked and turned into the simulation library's plain sph::SceneDesc (and the server
// table's values the scene names). Server side: clients send scenes as JSON text.
#pragma once

#include <stdexcept>
#include <string>
#include <string_view>

#include "server_parameters.h"
#include "sph/scene.h"

namespace sph {
namespace v1 {
class Body;
class Scene;
}  // namespace v1

// A scene that cannot be used. The message names the field and what was wrong with it.
class SceneError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Fields not given keep the defaults of sph::default_scene()'s box and of the parameter table.
// A scene without any fluid block or sphere is refused. "parameters" may name values of the
// server's table too (mesh_spacing, mesh_rate): they are checked alike and written to
// `server_values` when given (else checked and dropped).
// Bodies' mesh files are read at once (sph/mesh_io.h); a relative path is taken from base_dir
// (load_scene_file: the scene file's folder; empty: the process's working directory). With
// confined (a scene sent to the server over the network), a mesh path must be relative and stay
// inside base_dir (no "..", not absolute): a client may not make the server read, or tell it
// whether there is, a file elsewhere.
SceneDesc scene_from_message(const v1::Scene& message,
                             server::ServerParameters* server_values = nullptr,
                             const std::string& base_dir = "", bool confined = false);
SceneDesc scene_from_json(std::string_view json, server::ServerParameters* server_values = nullptr,
                          const std::string& base_dir = "", bool confined = false);
SceneDesc load_scene_file(const std::string& path,
                          server::ServerParameters* server_values = nullptr);

// One body of a scene (or of an AddBody command), its fields named from `field` ("bodies[2]"):
// the shape's own sizes and none of another's, a kind, a finite pose, a mesh read at once (from
// base_dir, confined as above). Not checked here: that it lies inside the box (validate_scene,
// Simulation::add_body).
BodyDesc body_from_message(const v1::Body& message, const std::string& field,
                           const std::string& base_dir = "", bool confined = false);

// The inverse, for sending a scene over the wire or writing it out.
void scene_to_message(const SceneDesc& scene, v1::Scene& out);
std::string scene_to_json(const SceneDesc& scene);

}  // namespace sph
