#include "sph/mesh_io.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <tuple>
#include <unordered_map>

namespace sph {
namespace {

std::string lower(std::string s) {
  for (char& c : s) c = char(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

// Vertices welded by their exact coordinates (STL repeats them per facet).
struct Welder {
  std::map<std::tuple<float, float, float>, std::uint32_t> index;
  TriangleMesh& mesh;
  std::uint32_t operator()(const Eigen::Vector3f& v) {
    const auto key = std::make_tuple(v.x(), v.y(), v.z());
    const auto [it, added] = index.emplace(key, std::uint32_t(mesh.vertices.size()));
    if (added) mesh.vertices.push_back(v);
    return it->second;
  }
};

TriangleMesh read_binary_stl(const std::string& bytes, std::uint32_t count,
                             const std::string& name) {
  TriangleMesh mesh;
  Welder weld{{}, mesh};
  for (std::uint32_t t = 0; t < count; ++t) {
    const char* facet = bytes.data() + 84 + std::size_t(t) * 50;
    std::array<std::uint32_t, 3> tri{};
    for (int v = 0; v < 3; ++v) {
      float xyz[3];
      std::memcpy(xyz, facet + 12 + 12 * v, sizeof xyz);  // after the normal
      const Eigen::Vector3f p(xyz[0], xyz[1], xyz[2]);
      if (!p.allFinite())
        throw MeshError(name + ": binary STL facet " + std::to_string(t) +
                        " has a non-finite vertex");
      tri[std::size_t(v)] = weld(p);
    }
    mesh.triangles.push_back(tri);
  }
  return mesh;
}

TriangleMesh read_ascii_stl(const std::string& text, const std::string& name) {
  std::istringstream in(text);
  std::string word;
  in >> word;
  if (lower(word) != "solid")
    throw MeshError(name + ": not an STL file (neither binary nor ASCII starting with 'solid')");
  TriangleMesh mesh;
  Welder weld{{}, mesh};
  std::vector<std::uint32_t> corners;
  int line_facets = 0;
  while (in >> word) {
    word = lower(word);
    if (word == "vertex") {
      double x, y, z;
      if (!(in >> x >> y >> z))
        throw MeshError(name + ": ASCII STL facet " + std::to_string(line_facets) +
                        ": 'vertex' needs three numbers");
      const Eigen::Vector3f p{float(x), float(y), float(z)};
      if (!p.allFinite())
        throw MeshError(name + ": ASCII STL facet " + std::to_string(line_facets) +
                        " has a non-finite vertex");
      corners.push_back(weld(p));
    } else if (word == "endloop") {
      if (corners.size() != 3)
        throw MeshError(name + ": ASCII STL facet " + std::to_string(line_facets) + " has " +
                        std::to_string(corners.size()) + " vertices, expected 3");
      mesh.triangles.push_back({corners[0], corners[1], corners[2]});
      corners.clear();
      ++line_facets;
    }
  }
  if (line_facets == 0 && text.find("facet") == std::string::npos)
    throw MeshError(name + ": not an STL mesh (no facets)");
  return mesh;
}

}  // namespace

TriangleMesh read_stl(const std::string& bytes, const std::string& name) {
  if (bytes.size() >= 84) {
    std::uint32_t count = 0;
    std::memcpy(&count, bytes.data() + 80, sizeof count);
    if (std::uint64_t(bytes.size()) == 84 + 50 * std::uint64_t(count))
      return read_binary_stl(bytes, count, name);
  }
  return read_ascii_stl(bytes, name);
}

TriangleMesh read_obj(const std::string& text, const std::string& name) {
  TriangleMesh mesh;
  std::istringstream in(text);
  std::string line;
  int line_number = 0;
  bool any_statement = false;
  while (std::getline(in, line)) {
    ++line_number;
    std::istringstream ls(line);
    std::string tag;
    if (!(ls >> tag) || tag[0] == '#') continue;
    const std::string where = name + ":" + std::to_string(line_number) + ": ";
    if (tag == "v") {
      double x, y, z;
      if (!(ls >> x >> y >> z)) throw MeshError(where + "'v' needs three numbers");
      const Eigen::Vector3f p{float(x), float(y), float(z)};
      if (!p.allFinite()) throw MeshError(where + "non-finite vertex");
      mesh.vertices.push_back(p);
      any_statement = true;
    } else if (tag == "f") {
      std::vector<std::uint32_t> corners;
      std::string item;
      while (ls >> item) {
        long index = 0;
        try {
          index = std::stol(item.substr(0, item.find('/')));
        } catch (const std::exception&) {
          throw MeshError(where + "bad face index '" + item + "'");
        }
        const long count = long(mesh.vertices.size());
        const long resolved = index > 0 ? index - 1 : count + index;
        if (index == 0 || resolved < 0 || resolved >= count)
          throw MeshError(where + "face index " + std::to_string(index) + " out of range (" +
                          std::to_string(count) + " vertices so far)");
        corners.push_back(std::uint32_t(resolved));
      }
      if (corners.size() < 3) throw MeshError(where + "a face needs at least three vertices");
      for (std::size_t k = 1; k + 1 < corners.size(); ++k)
        mesh.triangles.push_back({corners[0], corners[k], corners[k + 1]});
      any_statement = true;
    } else if (tag == "vn" || tag == "vt" || tag == "o" || tag == "g" || tag == "s" ||
               tag == "usemtl" || tag == "mtllib" || tag == "l" || tag == "vp") {
      any_statement = true;
    } else {
      throw MeshError(where + "not an OBJ statement");
    }
  }
  if (!any_statement) throw MeshError(name + ": not an OBJ mesh (no vertices or faces)");
  return mesh;
}

void check_closed(TriangleMesh& mesh, const std::string& name) {
  std::vector<std::array<std::uint32_t, 3>> kept;
  kept.reserve(mesh.triangles.size());
  for (const auto& t : mesh.triangles) {
    if (t[0] == t[1] || t[1] == t[2] || t[0] == t[2]) continue;
    const Eigen::Vector3f &a = mesh.vertices[t[0]], &b = mesh.vertices[t[1]],
                          &c = mesh.vertices[t[2]];
    if ((b - a).cross(c - a).squaredNorm() == 0) continue;
    kept.push_back(t);
  }
  mesh.triangles = std::move(kept);
  if (mesh.triangles.empty()) throw MeshError(name + ": the mesh has no triangles");
  // Each directed edge once, and its reverse once.
  std::unordered_map<std::uint64_t, int> directed;
  const auto key = [](std::uint32_t a, std::uint32_t b) { return (std::uint64_t(a) << 32) | b; };
  for (const auto& t : mesh.triangles)
    for (int e = 0; e < 3; ++e) {
      const std::uint32_t a = t[std::size_t(e)], b = t[std::size_t((e + 1) % 3)];
      if (++directed[key(a, b)] > 1)
        throw MeshError(name +
                        ": the mesh is not consistently oriented or not a simple closed "
                        "surface (edge " +
                        std::to_string(a) + "-" + std::to_string(b) +
                        " appears twice in the same direction)");
    }
  for (const auto& [k, count] : directed) {
    const std::uint32_t a = std::uint32_t(k >> 32), b = std::uint32_t(k & 0xffffffffu);
    if (!directed.contains(key(b, a)))
      throw MeshError(name + ": the mesh is not closed (watertight): edge " + std::to_string(a) +
                      "-" + std::to_string(b) + " borders only one triangle");
  }
  if (enclosed_volume(mesh) < 0)
    for (auto& t : mesh.triangles) std::swap(t[1], t[2]);
}

double enclosed_volume(const TriangleMesh& mesh) {
  double volume = 0;
  for (const auto& t : mesh.triangles) {
    const Eigen::Vector3d a = mesh.vertices[t[0]].cast<double>(),
                          b = mesh.vertices[t[1]].cast<double>(),
                          c = mesh.vertices[t[2]].cast<double>();
    volume += a.dot(b.cross(c)) / 6.0;
  }
  return volume;
}

TriangleMesh read_mesh_file(const std::string& path) {
  // Scenes come over the wire too: only a regular file of bounded size is read (not a device or
  // a pipe that never ends).
  std::error_code ec;
  const auto status = std::filesystem::status(path, ec);
  if (ec || !std::filesystem::exists(status))
    throw MeshError(path + ": cannot open the mesh file (does it exist?)");
  if (!std::filesystem::is_regular_file(status))
    throw MeshError(path + ": not a mesh file (not a regular file)");
  if (std::filesystem::file_size(path, ec) > kMaxMeshFileBytes || ec)
    throw MeshError(path + ": the mesh file is larger than " +
                    std::to_string(kMaxMeshFileBytes >> 20) + " MiB");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw MeshError(path + ": cannot open the mesh file (does it exist?)");
  std::ostringstream bytes;
  bytes << in.rdbuf();
  const std::string ext = lower(path.substr(std::min(path.size(), path.rfind('.'))));
  TriangleMesh mesh;
  if (ext == ".stl")
    mesh = read_stl(bytes.str(), path);
  else if (ext == ".obj")
    mesh = read_obj(bytes.str(), path);
  else
    throw MeshError(path + ": not a mesh file (expected a .obj or .stl file)");
  check_closed(mesh, path);
  return mesh;
}

}  // namespace sph
