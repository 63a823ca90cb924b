#include "sph/surface_mesh_check.h"

#include <cmath>
#include <cstdint>
#include <sstream>
#include <unordered_map>

namespace sph {

Eigen::Vector3f mesh_vertex(const SurfaceMesh& mesh, std::size_t i) {
  return {mesh.vertices[3 * i], mesh.vertices[3 * i + 1], mesh.vertices[3 * i + 2]};
}

Eigen::Vector3f mesh_normal(const SurfaceMesh& mesh, std::size_t i) {
  return {mesh.normals[3 * i], mesh.normals[3 * i + 1], mesh.normals[3 * i + 2]};
}

std::string topology_problem(const SurfaceMesh& mesh, double min_area) {
  std::ostringstream err;
  const std::size_t nv = mesh.vertex_count();
  if (mesh.vertices.size() != 3 * nv || mesh.normals.size() != mesh.vertices.size() ||
      mesh.indices.size() % 3 != 0)
    return "array sizes do not match";
  for (std::size_t i = 0; i < nv; ++i) {
    if (!mesh_vertex(mesh, i).allFinite()) return "non-finite vertex";
    if (std::abs(mesh_normal(mesh, i).norm() - 1.0f) > 1e-4f) return "normal not of unit length";
  }
  const auto key = [](std::uint32_t a, std::uint32_t b) { return std::uint64_t(a) << 32 | b; };
  std::unordered_map<std::uint64_t, int> directed;
  // Around vertex a of triangle (a, b, c) the fan continues with the link edge b -> c.
  std::vector<std::unordered_map<std::uint32_t, std::uint32_t>> link(nv);
  for (std::size_t t = 0; t < mesh.triangle_count(); ++t) {
    const std::uint32_t* v = &mesh.indices[3 * t];
    for (int k = 0; k < 3; ++k)
      if (v[k] >= nv) return "index out of range";
    if (v[0] == v[1] || v[1] == v[2] || v[0] == v[2]) {
      err << "triangle " << t << " repeats a vertex";
      return err.str();
    }
    const Eigen::Vector3d a = mesh_vertex(mesh, v[0]).cast<double>(),
                          b = mesh_vertex(mesh, v[1]).cast<double>(),
                          c = mesh_vertex(mesh, v[2]).cast<double>();
    const double area = 0.5 * (b - a).cross(c - a).norm();
    if (!(area >= min_area)) {
      err << "triangle " << t << " is degenerate (area " << area << ")";
      return err.str();
    }
    for (int k = 0; k < 3; ++k) {
      if (++directed[key(v[k], v[(k + 1) % 3])] > 1) {
        err << "directed edge " << v[k] << "->" << v[(k + 1) % 3] << " used twice";
        return err.str();
      }
      if (!link[v[k]].emplace(v[(k + 1) % 3], v[(k + 2) % 3]).second) {
        err << "vertex " << v[k] << ": two fans start at the same neighbour";
        return err.str();
      }
    }
  }
  for (const auto& [k, count] : directed) {
    const std::uint64_t reverse = (k << 32) | (k >> 32);
    if (!directed.count(reverse)) {
      err << "edge " << (k >> 32) << "-" << (k & 0xffffffffu)
          << " is used by one triangle only (a hole or border)";
      return err.str();
    }
  }
  for (std::size_t i = 0; i < nv; ++i) {
    const auto& fan = link[i];
    if (fan.empty()) return "a vertex used by no triangle";
    std::uint32_t at = fan.begin()->first;
    std::size_t steps = 0;
    do {
      const auto it = fan.find(at);
      if (it == fan.end()) return "a vertex's fan is open";
      at = it->second;
      ++steps;
    } while (at != fan.begin()->first && steps <= fan.size());
    if (steps != fan.size()) {
      err << "vertex " << i << " joins " << fan.size() << " triangles in more than one fan";
      return err.str();
    }
  }
  return "";
}

double enclosed_volume(const SurfaceMesh& mesh) {
  double six_v = 0;
  for (std::size_t t = 0; t < mesh.triangle_count(); ++t) {
    const std::uint32_t* v = &mesh.indices[3 * t];
    six_v += mesh_vertex(mesh, v[0])
                 .cast<double>()
                 .dot(mesh_vertex(mesh, v[1])
                          .cast<double>()
                          .cross(mesh_vertex(mesh, v[2]).cast<double>()));
  }
  return six_v / 6.0;
}

}  // namespace sph
