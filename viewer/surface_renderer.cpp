#include "surface_renderer.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "surface_shaders.h"

namespace sph::viewer {
namespace {

// Samples on each side of a smoothing tap at most; wider kernels are strided.
constexpr int kMaxTaps = 12;
// The thickness is summed at this fraction of the picture's size: it varies slowly and its
// sprites are the most numerous fragments.
constexpr int kThicknessDivisor = 2;
// Standard deviation of the thickness blur, in pixels of the thickness target.
constexpr float kThicknessBlurPx = 1.5f;

const char* status_name(GLenum status) {
  switch (status) {
    case GL_FRAMEBUFFER_UNSUPPORTED:
      return "unsupported";
    case GL_FRAMEBUFFER_INCOMPLETE_ATTACHMENT:
      return "incomplete attachment";
    case GL_FRAMEBUFFER_INCOMPLETE_MISSING_ATTACHMENT:
      return "missing attachment";
    default:
      return "incomplete";
  }
}

void set_texture(const GlTexture& texture, GLint internal_format, GLenum format, GLenum type,
                 int width, int height, GLint filter) {
  glBindTexture(GL_TEXTURE_2D, texture.get());
  glTexImage2D(GL_TEXTURE_2D, 0, internal_format, width, height, 0, format, type, nullptr);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, filter);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, filter);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
}

// Attaches `colour` (and `depth`, when given) to `fbo`; throws SurfaceUnavailable naming `what`
// when the result cannot be rendered into.
void attach(const GlFramebuffer& fbo, const GlTexture& colour, const GlRenderbuffer* depth,
            const char* what) {
  glBindFramebuffer(GL_FRAMEBUFFER, fbo.get());
  glFramebufferTexture2D(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_TEXTURE_2D, colour.get(), 0);
  glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER,
                            depth ? depth->get() : 0);
  const GLenum status = glCheckFramebufferStatus(GL_FRAMEBUFFER);
  glBindFramebuffer(GL_FRAMEBUFFER, 0);
  if (status != GL_FRAMEBUFFER_COMPLETE)
    throw SurfaceUnavailable(std::string("cannot render into ") + what + " (framebuffer " +
                             status_name(status) + ")");
}

GlProgram build(const char* what, const char* vs, const char* fs) {
  try {
    return build_program(what, vs, fs);
  } catch (const std::runtime_error& e) {
    throw SurfaceUnavailable(e.what());
  }
}

GLint location(const GlProgram& program, const char* name) {
  try {
    return uniform_location(program, name);
  } catch (const std::runtime_error& e) {
    throw SurfaceUnavailable(e.what());
  }
}

void bind_texture(int unit, const GlTexture& texture, GLint sampler) {
  glActiveTexture(GL_TEXTURE0 + unit);
  glBindTexture(GL_TEXTURE_2D, texture.get());
  glUniform1i(sampler, unit);
}

}  // namespace

SurfaceRenderer::SurfaceRenderer(bool deny_float_targets)
    : depth_program_(
          build("surface depth", shaders::kSurfaceSpriteVertex, shaders::kSurfaceDepthFragment)),
      depth_view_(location(depth_program_, "view")),
      depth_projection_(location(depth_program_, "projection")),
      depth_radius_(location(depth_program_, "radius")),
      depth_pixel_scale_(location(depth_program_, "pixel_scale")),
      thickness_program_(build("surface thickness", shaders::kSurfaceSpriteVertex,
                               shaders::kSurfaceThicknessFragment)),
      thickness_view_(location(thickness_program_, "view")),
      thickness_projection_(location(thickness_program_, "projection")),
      thickness_radius_(location(thickness_program_, "radius")),
      thickness_pixel_scale_(location(thickness_program_, "pixel_scale")),
      smooth_program_(
          build("surface smoothing", shaders::kFullScreenVertex, shaders::kSmoothDepthFragment)),
      smooth_input_(location(smooth_program_, "depth_in")),
      smooth_step_(location(smooth_program_, "step_uv")),
      smooth_sigma_(location(smooth_program_, "sigma_m")),
      smooth_pixels_per_m_(location(smooth_program_, "pixels_per_m")),
      smooth_depth_sigma_(location(smooth_program_, "depth_sigma")),
      smooth_max_taps_(location(smooth_program_, "max_taps")),
      blur_program_(build("thickness blur", shaders::kFullScreenVertex, shaders::kBlurFragment)),
      blur_input_(location(blur_program_, "value_in")),
      blur_step_(location(blur_program_, "step_uv")),
      blur_sigma_(location(blur_program_, "sigma_px")),
      shade_program_(
          build("surface shading", shaders::kFullScreenVertex, shaders::kSurfaceShadeFragment)),
      shade_depth_(location(shade_program_, "depth_in")),
      shade_thickness_(location(shade_program_, "thickness_in")),
      shade_scene_(location(shade_program_, "scene_in")),
      shade_texel_(location(shade_program_, "texel")),
      shade_projection_(location(shade_program_, "projection")),
      shade_eye_to_world_(location(shade_program_, "eye_to_world")),
      shade_light_(location(shade_program_, "light_eye")),
      shade_colour_(location(shade_program_, "water_colour")),
      shade_absorption_(location(shade_program_, "absorption")),
      shade_scattering_(location(shade_program_, "scattering")),
      shade_refraction_(location(shade_program_, "refraction")),
      empty_vao_(make_vertex_array()),
      depth_buffer_(make_renderbuffer()),
      scene_(make_texture()),
      eye_depth_{make_texture(), make_texture()},
      thickness_{make_texture(), make_texture()},
      scene_fbo_(make_framebuffer()),
      eye_depth_fbo_{make_framebuffer(), make_framebuffer()},
      thickness_fbo_{make_framebuffer(), make_framebuffer()} {
  if (deny_float_targets)
    throw SurfaceUnavailable("cannot render into float textures (denied for testing)");
  // Small targets prove the formats; draw() sizes them to the picture.
  resize(16, 16);
}

void SurfaceRenderer::resize(int width, int height) {
  if (width == width_ && height == height_) return;
  width_ = width;
  height_ = height;
  const int tw = std::max(1, width / kThicknessDivisor);
  const int th = std::max(1, height / kThicknessDivisor);

  glBindRenderbuffer(GL_RENDERBUFFER, depth_buffer_.get());
  glRenderbufferStorage(GL_RENDERBUFFER, GL_DEPTH_COMPONENT24, width, height);
  glBindRenderbuffer(GL_RENDERBUFFER, 0);
  set_texture(scene_, GL_RGBA8, GL_RGBA, GL_UNSIGNED_BYTE, width, height, GL_LINEAR);
  attach(scene_fbo_, scene_, &depth_buffer_, "an RGBA8 texture with a depth buffer");
  // Depth is read texel by texel: interpolating across a silhouette would invent fluid.
  for (int i = 0; i < 2; ++i) {
    set_texture(eye_depth_[i], GL_R32F, GL_RED, GL_FLOAT, width, height, GL_NEAREST);
    attach(eye_depth_fbo_[i], eye_depth_[i], i == 0 ? &depth_buffer_ : nullptr,
           "an R32F float texture");
    set_texture(thickness_[i], GL_R16F, GL_RED, GL_FLOAT, tw, th, GL_LINEAR);
    attach(thickness_fbo_[i], thickness_[i], nullptr, "an R16F float texture");
  }
  glBindTexture(GL_TEXTURE_2D, 0);
}

void SurfaceRenderer::draw_sprites(const SurfaceInputs& in, const GlProgram& program, GLint view,
                                   GLint proj, GLint radius, GLint pixel_scale, int target_height) {
  glUseProgram(program.get());
  glUniformMatrix4fv(view, 1, GL_FALSE, in.view.data());
  glUniformMatrix4fv(proj, 1, GL_FALSE, in.projection.data());
  glUniform1f(radius, in.style.sphere_radius);
  glUniform1f(pixel_scale, in.projection(1, 1) * static_cast<float>(target_height));
  glBindVertexArray(in.particle_vao);
  glDrawArrays(GL_POINTS, 0, in.particle_count);
}

void SurfaceRenderer::draw(const SurfaceInputs& in, const std::function<void()>& draw_scene,
                           const std::function<void(const char*)>& pass_done) {
  resize(std::max(in.width, 1), std::max(in.height, 1));
  const int tw = std::max(1, width_ / kThicknessDivisor);
  const int th = std::max(1, height_ / kThicknessDivisor);
  glDisable(GL_BLEND);
  glDisable(GL_CULL_FACE);

  // The picture behind the fluid, to be seen through it.
  glBindFramebuffer(GL_FRAMEBUFFER, scene_fbo_.get());
  glViewport(0, 0, width_, height_);
  draw_scene();
  pass_done("scene");

  // Depth of the nearest sphere surface; 0 where there is none.
  glBindFramebuffer(GL_FRAMEBUFFER, eye_depth_fbo_[0].get());
  glClearColor(0, 0, 0, 0);
  glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
  glEnable(GL_DEPTH_TEST);
  glDepthFunc(GL_LESS);
  glDepthMask(GL_TRUE);
  glDisable(GL_BLEND);
  glEnable(GL_PROGRAM_POINT_SIZE);
  if (in.particle_count > 0)
    draw_sprites(in, depth_program_, depth_view_, depth_projection_, depth_radius_,
                 depth_pixel_scale_, height_);
  pass_done("depth");

  // Smoothing: horizontal into the second target, vertical back into the first.
  glDisable(GL_DEPTH_TEST);
  glDepthMask(GL_FALSE);
  glBindVertexArray(empty_vao_.get());
  glUseProgram(smooth_program_.get());
  glUniform1f(smooth_sigma_, in.style.smoothing_sigma);
  glUniform1f(smooth_pixels_per_m_, in.projection(1, 1) * 0.5f * static_cast<float>(height_));
  glUniform1f(smooth_depth_sigma_, in.style.depth_sigma);
  glUniform1i(smooth_max_taps_, kMaxTaps);
  for (int k = 0; k < in.style.iterations; ++k) {
    for (int pass = 0; pass < 2; ++pass) {
      glBindFramebuffer(GL_FRAMEBUFFER, eye_depth_fbo_[1 - pass].get());
      bind_texture(0, eye_depth_[pass], smooth_input_);
      if (pass == 0)
        glUniform2f(smooth_step_, 1.0f / static_cast<float>(width_), 0.0f);
      else
        glUniform2f(smooth_step_, 0.0f, 1.0f / static_cast<float>(height_));
      glDrawArrays(GL_TRIANGLES, 0, 3);
    }
  }
  pass_done("smoothing");

  // Thickness: every sphere's chord, summed, then blurred.
  glBindFramebuffer(GL_FRAMEBUFFER, thickness_fbo_[0].get());
  glViewport(0, 0, tw, th);
  glClear(GL_COLOR_BUFFER_BIT);
  glEnable(GL_BLEND);
  glBlendFunc(GL_ONE, GL_ONE);
  if (in.particle_count > 0)
    draw_sprites(in, thickness_program_, thickness_view_, thickness_projection_, thickness_radius_,
                 thickness_pixel_scale_, th);
  glDisable(GL_BLEND);
  glBindVertexArray(empty_vao_.get());
  glUseProgram(blur_program_.get());
  glUniform1f(blur_sigma_, kThicknessBlurPx);
  for (int pass = 0; pass < 2; ++pass) {
    glBindFramebuffer(GL_FRAMEBUFFER, thickness_fbo_[1 - pass].get());
    bind_texture(0, thickness_[pass], blur_input_);
    if (pass == 0)
      glUniform2f(blur_step_, 1.0f / static_cast<float>(tw), 0.0f);
    else
      glUniform2f(blur_step_, 0.0f, 1.0f / static_cast<float>(th));
    glDrawArrays(GL_TRIANGLES, 0, 3);
  }
  pass_done("thickness");

  // Shading into the default framebuffer, with the fluid's depth for what is drawn after.
  glBindFramebuffer(GL_FRAMEBUFFER, 0);
  glViewport(0, 0, width_, height_);
  glClear(GL_DEPTH_BUFFER_BIT);
  glEnable(GL_DEPTH_TEST);
  glDepthFunc(GL_ALWAYS);
  glDepthMask(GL_TRUE);
  glUseProgram(shade_program_.get());
  bind_texture(0, eye_depth_[0], shade_depth_);
  bind_texture(1, thickness_[0], shade_thickness_);
  bind_texture(2, scene_, shade_scene_);
  glUniform2f(shade_texel_, 1.0f / static_cast<float>(width_), 1.0f / static_cast<float>(height_));
  glUniformMatrix4fv(shade_projection_, 1, GL_FALSE, in.projection.data());
  // The view's rotation is orthonormal: its transpose takes eye directions back to the world.
  const Eigen::Matrix3f eye_to_world = in.view.topLeftCorner<3, 3>().transpose();
  glUniformMatrix3fv(shade_eye_to_world_, 1, GL_FALSE, eye_to_world.data());
  const Eigen::Vector3f light =
      (in.view.topLeftCorner<3, 3>() * Eigen::Vector3f(-0.4f, 0.8f, 0.5f)).normalized();
  glUniform3fv(shade_light_, 1, light.data());
  glUniform3fv(shade_colour_, 1, in.style.colour.data());
  glUniform3fv(shade_absorption_, 1, in.style.absorption_per_m.data());
  glUniform1f(shade_scattering_, in.style.scattering_per_m);
  glUniform1f(shade_refraction_, in.style.refraction);
  glBindVertexArray(empty_vao_.get());
  glDrawArrays(GL_TRIANGLES, 0, 3);
  glActiveTexture(GL_TEXTURE0);
  glDepthFunc(GL_LEQUAL);
  pass_done("shading");
}

}  // namespace sph::viewer
