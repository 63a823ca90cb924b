// The surface mode: a smooth, shaded water surface drawn in screen space from the particle
// positions alone, after van der Laan, Green and Sainz, "Screen Space Fluid Rendering with
// Curvature Flow" (I3D 2009); the passes are described in surface_shaders.h. Its targets are
// float textures (eye depth, thickness) besides an 8-bit copy of the scene behind the fluid.
//
// Construction checks that the context can render into those float formats and builds the
// programs; when it cannot, it throws SurfaceUnavailable with the reason, and the viewer goes on
// with the modes that need nothing beyond GL 3.3 core.
#pragma once

#include <Eigen/Core>
#include <functional>
#include <stdexcept>

#include "gl_program.h"
#include "surface_style.h"

namespace sph::viewer {

struct SurfaceUnavailable : std::runtime_error {
  using std::runtime_error::runtime_error;
};

struct SurfaceInputs {
  Eigen::Matrix4f view = Eigen::Matrix4f::Identity();
  Eigen::Matrix4f projection = Eigen::Matrix4f::Identity();
  int width = 1, height = 1;
  GLuint particle_vao = 0;  // positions in attribute 0
  GLsizei particle_count = 0;
  SurfaceWorldStyle style;
};

class SurfaceRenderer {
 public:
  // `deny_float_targets` makes the check fail as it would on a context without renderable float
  // textures (for tests of the fallback).
  explicit SurfaceRenderer(bool deny_float_targets = false);

  // Draws the surface into the default framebuffer over the picture `draw_scene` draws (called
  // with the scene target bound and cleared), writing the fluid's window depth. `pass_done(name)`
  // is called after each pass, for timing.
  void draw(const SurfaceInputs& in, const std::function<void()>& draw_scene,
            const std::function<void(const char*)>& pass_done);

 private:
  void resize(int width, int height);
  void draw_sprites(const SurfaceInputs& in, const GlProgram& program, GLint view, GLint proj,
                    GLint radius, GLint pixel_scale, int target_height);

  GlProgram depth_program_;
  GLint depth_view_, depth_projection_, depth_radius_, depth_pixel_scale_;
  GlProgram thickness_program_;
  GLint thickness_view_, thickness_projection_, thickness_radius_, thickness_pixel_scale_;
  GlProgram smooth_program_;
  GLint smooth_input_, smooth_step_, smooth_sigma_, smooth_pixels_per_m_, smooth_depth_sigma_,
      smooth_max_taps_;
  GlProgram blur_program_;
  GLint blur_input_, blur_step_, blur_sigma_;
  GlProgram shade_program_;
  GLint shade_depth_, shade_thickness_, shade_scene_, shade_texel_, shade_projection_,
      shade_eye_to_world_, shade_light_, shade_colour_, shade_absorption_, shade_scattering_,
      shade_refraction_;
  GlVertexArray empty_vao_;  // full-screen passes read no attributes, but core needs a VAO

  int width_ = 0, height_ = 0;
  GlRenderbuffer depth_buffer_;  // window depth, shared by the scene and depth passes
  GlTexture scene_;              // RGBA8, the picture behind the fluid
  GlTexture eye_depth_[2];       // R32F, ping-pong for the smoothing
  GlTexture thickness_[2];       // R16F at half size, ping-pong for the blur
  GlFramebuffer scene_fbo_, eye_depth_fbo_[2], thickness_fbo_[2];
};

}  // namespace sph::viewer
