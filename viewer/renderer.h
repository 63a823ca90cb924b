// Draws one picture in one of the drawing modes (draw_mode.h): the particles as sphere-shaded
// point sprites, the screen-space water surface (surface_renderer.h), or the surface mesh, with
// the container as a transparent cube with solid edges. Frames are uploaded to GL buffers once,
// when they arrive, as the packed float32 bytes they travel in; drawing does no per-particle work
// on the CPU. Needs a current OpenGL 3.3 core context for its whole life.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "bodies.h"
#include "colours.h"
#include "draw_mode.h"
#include "gl_program.h"
#include "pass_times.h"
#include "sph.pb.h"
#include "surface_renderer.h"
#include "surface_style.h"

namespace sph::viewer {

struct DrawSettings {
  Eigen::Matrix4f view = Eigen::Matrix4f::Identity();
  Eigen::Matrix4f projection = Eigen::Matrix4f::Identity();
  int viewport_width = 1;
  int viewport_height = 1;
  DrawMode mode = DrawMode::particles;
  // Particles drawn in the particles mode and under the mesh in the mesh mode.
  bool show_particles = true;
  SurfaceStyle surface;
  // Speed (m/s) drawn as white when colouring by speed; the frames' own maximum when 0.
  float speed_scale = 0;
  // The solid bodies with their poses (their shapes uploaded by set_body_shapes), drawn in every
  // mode; the one with id `dragged_body` (0: none) in the dragged colour.
  const std::vector<BodyModel>* bodies = nullptr;
  std::uint32_t dragged_body = 0;
};

class Renderer {
 public:
  // Builds the programs and the cube; throws std::runtime_error with the driver's message. The
  // surface mode is left out, with the reason kept, when the context cannot draw it;
  // `deny_float_targets` pretends so (surface_renderer.h).
  explicit Renderer(bool deny_float_targets = false);

  // What this context can draw; the surface mode may go after the first frames (a target of a
  // new size refused), never come back.
  DrawModeSupport support() const { return {.surface = surface_.has_value()}; }
  // Why the surface mode cannot be drawn; empty when it can.
  const std::string& surface_unavailable() const { return surface_unavailable_; }
  // With a sink, every pass ends in glFinish and its time goes there; nullptr for none.
  void set_pass_times(PassTimes* sink) { pass_times_ = sink; }

  // Uploads a particle frame (already checked by the subscriber: sizes match the count).
  void upload_particles(const sph::v1::ParticleFrame& frame);
  void upload_mesh(const sph::v1::MeshFrame& frame);
  void clear_mesh() { mesh_indices_ = 0; }
  // The bodies' surfaces (bodies.h, body_triangles), one buffer each, in the order of `bodies`;
  // drawing then takes each body's pose from DrawSettings::bodies.
  void set_body_shapes(const std::vector<BodyModel>& bodies);
  // The box orientation of the last particle frame, world from box frame.
  const Eigen::Quaternionf& box_orientation() const { return box_orientation_; }
  const Eigen::Vector3f& box_size() const { return box_size_; }

  void draw(const DrawSettings& settings);

  std::uint32_t particle_count() const { return particle_count_; }
  // The speed drawn as white when colouring by speed and DrawSettings::speed_scale is 0, m/s.
  float speed_scale() const { return speed_scale_m_s_; }

 private:
  void draw_particles(const DrawSettings& s, const Eigen::Matrix4f& view_projection);
  void draw_mesh(const Eigen::Matrix4f& view_projection);
  using PassDone = std::function<void(const char*)>;
  void clear_scene();
  // Throws SurfaceUnavailable when the targets cannot be sized to the picture.
  void draw_surface(const DrawSettings& s, const Eigen::Matrix4f& view_projection,
                    const PassDone& pass_done);
  void draw_box(const Eigen::Matrix4f& view_projection, bool faces = true);
  void draw_bodies(const DrawSettings& s, const Eigen::Matrix4f& view_projection);

  std::optional<SurfaceRenderer> surface_;
  std::string surface_unavailable_;
  PassTimes* pass_times_ = nullptr;

  GlProgram particle_program_;
  GLint particle_view_projection_, particle_radius_, particle_pixel_scale_, particle_speed_scale_;
  GlVertexArray particle_vao_;
  GlBuffer positions_;
  GlBuffer speeds_;
  std::uint32_t particle_count_ = 0;
  bool has_speed_ = false;
  float particle_radius_m_ = 0;
  float speed_scale_m_s_ = 0;

  GlProgram mesh_program_;
  GLint mesh_view_projection_, mesh_light_;
  GlVertexArray mesh_vao_;
  GlBuffer mesh_vertices_;
  GlBuffer mesh_normals_;
  GlBuffer mesh_index_buffer_;
  GLsizei mesh_indices_ = 0;

  GlProgram body_program_;
  GLint body_mvp_, body_rotation_, body_light_, body_colour_;
  struct BodyBuffers {
    std::uint32_t id = 0;
    GlVertexArray vao;
    GlBuffer positions, normals;
    GLsizei vertices = 0;
  };
  std::vector<BodyBuffers> body_buffers_;

  GlProgram box_program_;
  GLint box_mvp_, box_tint_;
  GlVertexArray box_vao_;
  GlBuffer box_corners_;
  GlBuffer box_faces_;
  GlBuffer box_edges_;
  Eigen::Quaternionf box_orientation_ = Eigen::Quaternionf::Identity();
  Eigen::Vector3f box_size_ = Eigen::Vector3f::Ones();
};

}  // namespace sph::viewer
