// Fuzz target: inline scene JSON (LoadScene.json on the wire, scene files on disk) through
// sph::scene_from_json, which must either return a scene or throw sph::SceneError, nothing else.
//
// Invariants beyond "no crash": an accepted scene passes the simulation's own checks or is refused
// by them with a message, and what scene_to_json writes for it loads again (the server relies on
// this to send scenes to clients).
#include <exception>
#include <string_view>

#include "fuzz_target.h"
#include "scene_loader.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view json(reinterpret_cast<const char*>(data), size);
  sph::SceneDesc scene;
  try {
    scene = sph::scene_from_json(json);
  } catch (const sph::SceneError& e) {
    sph::fuzz::require(*e.what() != '\0', "SceneError without a message");
    return 0;
  }
  // Other exception types escape and libFuzzer reports them: the loader promises SceneError only.
  const std::string written = sph::scene_to_json(scene);
  try {
    sph::scene_from_json(written);
  } catch (const sph::SceneError& e) {
    std::cerr << "accepted scene " << json << "\nwritten as " << written
              << "\nrefused: " << e.what() << std::endl;
    sph::fuzz::violated("an accepted scene does not load again after scene_to_json");
  }
  return 0;
}
