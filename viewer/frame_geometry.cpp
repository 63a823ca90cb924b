#include "frame_geometry.h"

#include <cmath>

namespace sph::viewer {

Eigen::Quaternionf orientation_from_wire(const google::protobuf::RepeatedField<float>& wxyz) {
  if (wxyz.size() != 4) return Eigen::Quaternionf::Identity();
  Eigen::Quaternionf q(wxyz[0], wxyz[1], wxyz[2], wxyz[3]);
  const float norm = q.norm();
  if (!std::isfinite(norm) || norm < 1e-6f) return Eigen::Quaternionf::Identity();
  q.coeffs() /= norm;
  return q;
}

Eigen::Vector3f box_size_from_wire(const google::protobuf::RepeatedField<float>& size) {
  if (size.size() != 3) return Eigen::Vector3f::Ones();
  const Eigen::Vector3f out(size[0], size[1], size[2]);
  for (int k = 0; k < 3; ++k)
    if (!std::isfinite(out[k]) || out[k] <= 0) return Eigen::Vector3f::Ones();
  return out;
}

}  // namespace sph::viewer
