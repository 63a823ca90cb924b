// Triangle meshes for solid bodies (sph/scene.h: BodyDesc): read from OBJ or STL (ASCII or
// binary) and checked to be closed, so that they have an inside.
#pragma once

#include <cstdint>
#include <stdexcept>
#include <string>

#include "sph/scene.h"

namespace sph {

// A file that is not a usable mesh; the message says which file and what is wrong.
class MeshError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// The largest mesh file read_mesh_file reads (a million triangles of binary STL is 50 MB).
constexpr std::uintmax_t kMaxMeshFileBytes = std::uintmax_t(64) << 20;

// Reads a mesh by its extension (.obj, .stl; either case). STL: binary when the file's size is
// 84 + 50 n for the n triangles its header gives, else ASCII ("solid ... facet ... vertex").
// STL's per-facet vertices are welded where they are equal. OBJ: "v x y z" and "f a b c ..."
// (indices 1-based or negative, "a/b/c" forms; polygons are fanned into triangles); other lines
// are ignored. Then check_closed. Throws MeshError.
TriangleMesh read_mesh_file(const std::string& path);
TriangleMesh read_stl(const std::string& bytes, const std::string& name);
TriangleMesh read_obj(const std::string& text, const std::string& name);

// Drops degenerate triangles (two equal vertex indices or zero area) and then requires a closed,
// consistently oriented surface: every edge in exactly two triangles, once in each direction.
// A mesh wound inside out (negative enclosed volume) is turned the right way round. Throws
// MeshError naming `name` and the first edge at fault.
void check_closed(TriangleMesh& mesh, const std::string& name);

// The volume the closed mesh encloses (divergence theorem over its triangles), m^3.
double enclosed_volume(const TriangleMesh& mesh);

}  // namespace sph
