// GLSL 3.30 sources of the screen-space water surface (surface_renderer.h), after W. J. van der
// Laan, S. Green and M. Sainz, "Screen Space Fluid Rendering with Curvature Flow", I3D 2009:
// sphere sprites write the eye-space depth of the nearest fluid surface, a filter smooths that
// depth, normals come from the smoothed depth's screen-space differences, additive sprites sum
// the fluid's thickness, and one full-screen pass shades the water from depth, normal and
// thickness. The smoothing is the paper's alternative to curvature flow, a separable bilateral
// filter, whose range term keeps fluid at different depths apart.
#pragma once

namespace sph::viewer::shaders {

// Shared by the depth and thickness sprites: the sphere's centre in eye space, and the point size
// that covers its disc (the same size rule as the particle sprites, shaders.h).
inline constexpr const char* kSurfaceSpriteVertex = R"(#version 330 core
layout(location = 0) in vec3 position;
uniform mat4 view;
uniform mat4 projection;
uniform float radius;       // m
uniform float pixel_scale;  // P11 * target height, pixels per (m / m of depth)
out vec3 centre_eye;
void main() {
  vec4 eye = view * vec4(position, 1.0);
  centre_eye = eye.xyz;
  gl_Position = projection * eye;
  gl_PointSize = max(radius * pixel_scale / gl_Position.w, 1.0);
}
)";

// Depth pass: the front of the sphere at this fragment, as a positive eye-space distance in the
// colour target and as window depth, so the nearest sphere wins the depth test.
inline constexpr const char* kSurfaceDepthFragment = R"(#version 330 core
in vec3 centre_eye;
uniform mat4 projection;
uniform float radius;
layout(location = 0) out float eye_depth;
void main() {
  vec2 p = gl_PointCoord * 2.0 - 1.0;
  p.y = -p.y;
  float r2 = dot(p, p);
  if (r2 > 1.0) discard;
  vec3 eye = centre_eye + vec3(p, sqrt(1.0 - r2)) * radius;
  eye_depth = -eye.z;
  vec4 clip = projection * vec4(eye, 1.0);
  gl_FragDepth = 0.5 * clip.z / clip.w + 0.5;
}
)";

// Thickness pass: the length of the ray's path through the sphere, summed by additive blending
// over every sphere on the ray (no depth test).
inline constexpr const char* kSurfaceThicknessFragment = R"(#version 330 core
in vec3 centre_eye;
uniform float radius;
layout(location = 0) out float thickness;
void main() {
  vec2 p = gl_PointCoord * 2.0 - 1.0;
  float r2 = dot(p, p);
  if (r2 > 1.0) discard;
  thickness = 2.0 * radius * sqrt(1.0 - r2);
}
)";

// One full-screen triangle; uv runs over [0, 1]^2 on the screen.
inline constexpr const char* kFullScreenVertex = R"(#version 330 core
out vec2 uv;
void main() {
  vec2 p = vec2((gl_VertexID << 1) & 2, gl_VertexID & 2);
  uv = p;
  gl_Position = vec4(2.0 * p - 1.0, 0.0, 1.0);
}
)";

// One direction of the separable bilateral filter on eye depth (0 marks no fluid and is never
// averaged in). The spatial width is a world length, so its pixel width shrinks with distance;
// wide kernels are sampled with a stride so the cost per pixel stays bounded. The range term
// measures each sample against the plane through this pixel along the local slope, not against
// this pixel's depth, so that a face seen obliquely is smoothed as much as one seen head-on while
// a step to fluid at another depth still cuts the average off. The slope is the central
// difference over one standard deviation, or the gentler one-sided difference at a step.
inline constexpr const char* kSmoothDepthFragment = R"(#version 330 core
in vec2 uv;
uniform sampler2D depth_in;
uniform vec2 step_uv;        // one texel along the filter's direction
uniform float sigma_m;       // spatial standard deviation, m
uniform float pixels_per_m;  // at an eye depth of 1 m: P11 * height / 2
uniform float depth_sigma;   // range standard deviation, m
uniform int max_taps;        // samples on each side at most
layout(location = 0) out float eye_depth;
void main() {
  float z = texture(depth_in, uv).r;
  float sigma_px = sigma_m * pixels_per_m / max(z, 1e-4);
  if (z <= 0.0 || sigma_px < 0.3) {
    eye_depth = z;
    return;
  }
  float k = max(1.0, floor(sigma_px + 0.5));
  float zp = texture(depth_in, uv + k * step_uv).r;
  float zm = texture(depth_in, uv - k * step_uv).r;
  float sp = (zp - z) / k, sm = (z - zm) / k;
  float slope = 0.0;
  if (zp > 0.0 && zm > 0.0) {
    float gentle = abs(sp) < abs(sm) ? sp : sm;
    float tilt = gentle * pixels_per_m / z;
    bool step = abs(sp - sm) * k > 2.0 * depth_sigma * sqrt(1.0 + tilt * tilt);
    slope = step ? gentle : 0.5 * (sp + sm);
  } else if (zp > 0.0)
    slope = sp;
  else if (zm > 0.0)
    slope = sm;

  // A bump of a given height on a face tilted away by an angle t changes the depth by 1 / cos t
  // times as much, so the range term widens with the slope (tan t = slope * pixels per m / z).
  float tilt = slope * pixels_per_m / z;
  float range = depth_sigma * sqrt(1.0 + tilt * tilt);

  int reach = int(ceil(2.0 * sigma_px));
  float stride = 1.0;
  if (reach > max_taps) {
    stride = float(reach) / float(max_taps);
    reach = max_taps;
  }
  float sum = 0.0, weights = 0.0;
  for (int i = -reach; i <= reach; ++i) {
    float offset = float(i) * stride;
    float s = texture(depth_in, uv + offset * step_uv).r;
    if (s <= 0.0) continue;
    float here = s - slope * offset;  // the sample carried along the slope to this pixel
    float dz = (here - z) / range;
    float x = offset / sigma_px;
    float w = exp(-0.5 * (x * x + dz * dz));
    sum += w * here;
    weights += w;
  }
  eye_depth = sum / weights;
}
)";

// One direction of a plain Gaussian blur of the thickness.
inline constexpr const char* kBlurFragment = R"(#version 330 core
in vec2 uv;
uniform sampler2D value_in;
uniform vec2 step_uv;
uniform float sigma_px;
layout(location = 0) out float value;
void main() {
  int reach = int(ceil(2.0 * sigma_px));
  float sum = 0.0, weights = 0.0;
  for (int i = -reach; i <= reach; ++i) {
    float x = float(i) / sigma_px;
    float w = exp(-0.5 * x * x);
    sum += w * texture(value_in, uv + float(i) * step_uv).r;
    weights += w;
  }
  value = sum / weights;
}
)";

// Shading. The eye-space position of a pixel follows from its depth and the projection; the
// normal is the cross product of the screen-space differences, each taken on the side where the
// depth changes least so that silhouettes and overlaps do not tilt it (van der Laan et al.). The
// water reflects a sky gradient by Schlick's Fresnel term, and shows the picture behind it
// shifted along the normal by the thickness, dimmed per channel by Beer-Lambert absorption
// while the water's own colour scatters in.
inline constexpr const char* kSurfaceShadeFragment = R"(#version 330 core
in vec2 uv;
uniform sampler2D depth_in;      // smoothed eye depth, 0 where there is no fluid
uniform sampler2D thickness_in;  // m
uniform sampler2D scene_in;      // the picture without the fluid
uniform vec2 texel;              // 1 / target size
uniform mat4 projection;
uniform mat3 eye_to_world;
uniform vec3 light_eye;          // unit, towards the light
uniform vec3 water_colour;
uniform vec3 absorption;         // 1/m per channel
uniform float scattering;        // 1/m
uniform float refraction;        // picture-plane shift per length of water
out vec4 colour;

vec3 eye_at(vec2 at, float z) {
  vec2 ndc = 2.0 * at - 1.0;
  return vec3(ndc.x * z / projection[0][0], ndc.y * z / projection[1][1], -z);
}

// The difference towards the neighbour whose depth is closer to this pixel's; `fallback` when
// neither neighbour has fluid.
vec3 difference(vec3 p, vec2 along, vec3 fallback) {
  float za = texture(depth_in, uv + along).r;
  float zb = texture(depth_in, uv - along).r;
  vec3 forward = eye_at(uv + along, za) - p;
  vec3 backward = p - eye_at(uv - along, zb);
  if (za > 0.0 && (zb <= 0.0 || abs(forward.z) <= abs(backward.z))) return forward;
  if (zb > 0.0) return backward;
  return fallback;
}

vec3 sky(vec3 d) {
  vec3 horizon = vec3(0.78, 0.86, 0.96);
  vec3 zenith = vec3(0.25, 0.45, 0.85);
  vec3 ground = vec3(0.16, 0.17, 0.20);
  return d.y >= 0.0 ? mix(horizon, zenith, sqrt(d.y)) : mix(horizon, ground, sqrt(-d.y));
}

void main() {
  float z = texture(depth_in, uv).r;
  vec3 behind_straight = texture(scene_in, uv).rgb;
  if (z <= 0.0) {
    colour = vec4(behind_straight, 1.0);
    gl_FragDepth = 1.0;
    return;
  }
  vec3 p = eye_at(uv, z);
  vec3 dx = difference(p, vec2(texel.x, 0.0), vec3(1.0, 0.0, 0.0));
  vec3 dy = difference(p, vec2(0.0, texel.y), vec3(0.0, 1.0, 0.0));
  vec3 n = normalize(cross(dx, dy));
  vec3 v = normalize(-p);
  if (dot(n, v) < 0.0) n = -n;

  float cos_v = clamp(dot(n, v), 0.0, 1.0);
  float fresnel = 0.02 + 0.98 * pow(1.0 - cos_v, 5.0);
  vec3 reflected = sky(normalize(eye_to_world * reflect(-v, n)));

  float t = texture(thickness_in, uv).r;
  vec2 shift = n.xy * refraction * t * vec2(projection[0][0], projection[1][1]) * 0.5 / z;
  vec3 behind = texture(scene_in, clamp(uv - shift, 0.0, 1.0)).rgb;
  float lit = 0.55 + 0.45 * max(dot(n, light_eye), 0.0);
  // Even the thinnest water (a lone drop) keeps some of its colour, or spray reads as bubbles.
  float opacity = 1.0 - 0.6 * exp(-scattering * t);
  vec3 body = mix(behind * exp(-absorption * t), water_colour * lit, opacity);

  vec3 h = normalize(light_eye + v);
  float specular = pow(max(dot(n, h), 0.0), 120.0);
  colour = vec4(mix(body, reflected, fresnel) + vec3(0.5 * specular), 1.0);
  vec4 clip = projection * vec4(p, 1.0);
  gl_FragDepth = 0.5 * clip.z / clip.w + 0.5;
}
)";

}  // namespace sph::viewer::shaders
