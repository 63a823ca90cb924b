#include "mesh_checks.h"

#include <cmath>

namespace sph::test {

std::vector<float> lattice_ball(const Eigen::Vector3f& centre, float r, float d) {
  std::vector<float> out;
  const int n = int(std::ceil(r / d)) + 1;
  for (int z = -n; z <= n; ++z)
    for (int y = -n; y <= n; ++y)
      for (int x = -n; x <= n; ++x) {
        const Eigen::Vector3f offset = d * Eigen::Vector3f(x + 0.5f, y + 0.5f, z + 0.5f);
        if (offset.norm() > r) continue;
        const Eigen::Vector3f p = centre + offset;
        out.insert(out.end(), {p.x(), p.y(), p.z()});
      }
  return out;
}

std::vector<float> lattice_block(const Eigen::Vector3f& min, const Eigen::Vector3f& max, float d) {
  std::vector<float> out;
  const Eigen::Vector3i n = ((max - min) / d).array().round().cast<int>();
  for (int z = 0; z < n.z(); ++z)
    for (int y = 0; y < n.y(); ++y)
      for (int x = 0; x < n.x(); ++x) {
        const Eigen::Vector3f p = min + d * Eigen::Vector3f(x + 0.5f, y + 0.5f, z + 0.5f);
        out.insert(out.end(), {p.x(), p.y(), p.z()});
      }
  return out;
}

std::vector<float> rotated(const std::vector<float>& positions,
                           const Eigen::Quaternionf& rotation) {
  std::vector<float> out(positions.size());
  for (std::size_t i = 0; i < positions.size(); i += 3) {
    const Eigen::Vector3f p =
        rotation * Eigen::Vector3f(positions[i], positions[i + 1], positions[i + 2]);
    out[i] = p.x();
    out[i + 1] = p.y();
    out[i + 2] = p.z();
  }
  return out;
}

}  // namespace sph::test
