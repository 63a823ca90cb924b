// GLSL 3.30 sources of the viewer's three programs: particles as point sprites shaded like spheres,
// the surface mesh, and the container (transparent faces and solid edges share one program).
#pragma once

namespace sph::viewer::shaders {

// Point size from the projection: a sphere of radius r at clip depth w spans
// r * P11 * viewport_height / w pixels (camera.h, sphere_diameter_px), so the sprites keep the
// particles' true size at every zoom.
inline constexpr const char* kParticleVertex = R"(#version 330 core
layout(location = 0) in vec3 position;
layout(location = 1) in float speed;
uniform mat4 view_projection;
uniform float radius;        // m
uniform float pixel_scale;   // P11 * viewport height, pixels per (m / m of depth)
uniform float speed_scale;   // 1 / speed shown as the hottest colour, s/m; 0 for plain blue
out vec3 base_colour;
void main() {
  gl_Position = view_projection * vec4(position, 1.0);
  gl_PointSize = max(radius * pixel_scale / gl_Position.w, 1.0);
  vec3 blue = vec3(0.12, 0.36, 0.95);
  float t = clamp(speed * speed_scale, 0.0, 1.0);
  // Slow water stays blue, fast water goes through cyan to white.
  base_colour = t < 0.5 ? mix(blue, vec3(0.2, 0.85, 0.95), 2.0 * t)
                        : mix(vec3(0.2, 0.85, 0.95), vec3(1.0), 2.0 * t - 1.0);
}
)";

// The sprite is shaded as a sphere: the normal of the visible hemisphere at the fragment is
// (x, y, sqrt(1 - x^2 - y^2)) in eye space, lit by a fixed light from the upper left front.
inline constexpr const char* kParticleFragment = R"(#version 330 core
in vec3 base_colour;
out vec4 colour;
void main() {
  vec2 p = gl_PointCoord * 2.0 - 1.0;
  p.y = -p.y;
  float r2 = dot(p, p);
  if (r2 > 1.0) discard;
  vec3 n = vec3(p, sqrt(1.0 - r2));
  vec3 l = normalize(vec3(-0.4, 0.6, 0.7));
  float diffuse = max(dot(n, l), 0.0);
  float specular = pow(max(dot(reflect(-l, n), vec3(0.0, 0.0, 1.0)), 0.0), 40.0);
  colour = vec4(base_colour * (0.3 + 0.7 * diffuse) + vec3(0.35 * specular), 1.0);
}
)";

inline constexpr const char* kMeshVertex = R"(#version 330 core
layout(location = 0) in vec3 position;
layout(location = 1) in vec3 normal;
uniform mat4 view_projection;
out vec3 world_normal;
void main() {
  gl_Position = view_projection * vec4(position, 1.0);
  world_normal = normal;
}
)";

inline constexpr const char* kMeshFragment = R"(#version 330 core
in vec3 world_normal;
uniform vec3 light_direction;  // unit, world frame, towards the light
out vec4 colour;
void main() {
  vec3 n = normalize(world_normal);
  // Two-sided: a ray may look into the mesh through a hole at the container wall.
  float diffuse = abs(dot(n, light_direction));
  colour = vec4(vec3(0.25, 0.55, 0.95) * (0.35 + 0.65 * diffuse), 0.75);
}
)";

inline constexpr const char* kBoxVertex = R"(#version 330 core
layout(location = 0) in vec3 corner;  // unit cube corner, components +-1
uniform mat4 model_view_projection;
void main() { gl_Position = model_view_projection * vec4(corner, 1.0); }
)";

inline constexpr const char* kBoxFragment = R"(#version 330 core
uniform vec4 tint;
out vec4 colour;
void main() { colour = tint; }
)";

// Solid bodies (viewer/bodies.h): opaque, lit from the same side as the mesh, two-sided (a body
// cut by the near plane shows its inside lit too).
inline constexpr const char* kBodyVertex = R"(#version 330 core
layout(location = 0) in vec3 position;  // body frame, scaled
layout(location = 1) in vec3 normal;
uniform mat4 model_view_projection;
uniform mat3 rotation;  // world from body frame
out vec3 world_normal;
void main() {
  gl_Position = model_view_projection * vec4(position, 1.0);
  world_normal = rotation * normal;
}
)";

inline constexpr const char* kBodyFragment = R"(#version 330 core
in vec3 world_normal;
uniform vec3 light_direction;  // unit, world frame, towards the light
uniform vec3 base_colour;
out vec4 colour;
void main() {
  vec3 n = normalize(world_normal);
  float diffuse = abs(dot(n, light_direction));
  colour = vec4(base_colour * (0.3 + 0.7 * diffuse), 1.0);
}
)";

}  // namespace sph::viewer::shaders
