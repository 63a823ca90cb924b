// The container's pose and size as a frame reports them, made safe for drawing: the subscriber has
// already checked the byte arrays (common/codec.h), these guard the few loose numbers.
#pragma once

#include <google/protobuf/repeated_field.h>
#include <Eigen/Core>
#include <Eigen/Geometry>

namespace sph::viewer {

// Box orientation (world from box frame) from the wire order [w, x, y, z]: identity when the
// array is absent or malformed (wrong length, non-finite, zero norm), normalised otherwise.
Eigen::Quaternionf orientation_from_wire(const google::protobuf::RepeatedField<float>& wxyz);

// Edge lengths [x, y, z] in m; [1, 1, 1] (the scene default) when absent or not positive finite.
Eigen::Vector3f box_size_from_wire(const google::protobuf::RepeatedField<float>& size);

}  // namespace sph::viewer
