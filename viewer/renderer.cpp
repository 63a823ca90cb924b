#include "renderer.h"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdint>

#include "frame_geometry.h"
#include "shaders.h"

namespace sph::viewer {
namespace {

// Corner k of the cube [-1, 1]^3 has x = bit 0, y = bit 1, z = bit 2.
constexpr std::array<float, 24> kCorners = {-1, -1, -1, 1, -1, -1, -1, 1, -1, 1, 1, -1,
                                            -1, -1, 1,  1, -1, 1,  -1, 1, 1,  1, 1, 1};
constexpr std::array<std::uint8_t, 36> kFaces = {0, 2, 1, 1, 2, 3, 4, 5, 6, 5, 7, 6,
                                                 0, 1, 4, 1, 5, 4, 2, 6, 3, 3, 6, 7,
                                                 0, 4, 2, 2, 4, 6, 1, 3, 5, 3, 7, 5};
constexpr std::array<std::uint8_t, 24> kEdges = {0, 1, 2, 3, 4, 5, 6, 7, 0, 2, 1, 3,
                                                 4, 6, 5, 7, 0, 4, 1, 5, 2, 6, 3, 7};

void upload(GLenum target, const GlBuffer& buffer, const std::string& bytes) {
  glBindBuffer(target, buffer.get());
  // A fresh store per frame ("orphaning") lets the driver keep drawing the old one meanwhile.
  glBufferData(target, static_cast<GLsizeiptr>(bytes.size()), bytes.data(), GL_STREAM_DRAW);
}

}  // namespace

Renderer::Renderer(bool deny_float_targets)
    : particle_program_(
          build_program("particle", shaders::kParticleVertex, shaders::kParticleFragment)),
      particle_view_projection_(uniform_location(particle_program_, "view_projection")),
      particle_radius_(uniform_location(particle_program_, "radius")),
      particle_pixel_scale_(uniform_location(particle_program_, "pixel_scale")),
      particle_speed_scale_(uniform_location(particle_program_, "speed_scale")),
      particle_vao_(make_vertex_array()),
      positions_(make_buffer()),
      speeds_(make_buffer()),
      mesh_program_(build_program("mesh", shaders::kMeshVertex, shaders::kMeshFragment)),
      mesh_view_projection_(uniform_location(mesh_program_, "view_projection")),
      mesh_light_(uniform_location(mesh_program_, "light_direction")),
      mesh_vao_(make_vertex_array()),
      mesh_vertices_(make_buffer()),
      mesh_normals_(make_buffer()),
      mesh_index_buffer_(make_buffer()),
      body_program_(build_program("body", shaders::kBodyVertex, shaders::kBodyFragment)),
      body_mvp_(uniform_location(body_program_, "model_view_projection")),
      body_rotation_(uniform_location(body_program_, "rotation")),
      body_light_(uniform_location(body_program_, "light_direction")),
      body_colour_(uniform_location(body_program_, "base_colour")),
      box_program_(build_program("box", shaders::kBoxVertex, shaders::kBoxFragment)),
      box_mvp_(uniform_location(box_program_, "model_view_projection")),
      box_tint_(uniform_location(box_program_, "tint")),
      box_vao_(make_vertex_array()),
      box_corners_(make_buffer()),
      box_faces_(make_buffer()),
      box_edges_(make_buffer()) {
  glBindVertexArray(particle_vao_.get());
  glBindBuffer(GL_ARRAY_BUFFER, positions_.get());
  glEnableVertexAttribArray(0);
  glVertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, 0, nullptr);
  glBindBuffer(GL_ARRAY_BUFFER, speeds_.get());
  glVertexAttribPointer(1, 1, GL_FLOAT, GL_FALSE, 0, nullptr);

  glBindVertexArray(mesh_vao_.get());
  glBindBuffer(GL_ARRAY_BUFFER, mesh_vertices_.get());
  glEnableVertexAttribArray(0);
  glVertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, 0, nullptr);
  glBindBuffer(GL_ARRAY_BUFFER, mesh_normals_.get());
  glEnableVertexAttribArray(1);
  glVertexAttribPointer(1, 3, GL_FLOAT, GL_FALSE, 0, nullptr);
  glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, mesh_index_buffer_.get());

  glBindVertexArray(box_vao_.get());
  glBindBuffer(GL_ARRAY_BUFFER, box_corners_.get());
  glBufferData(GL_ARRAY_BUFFER, sizeof(kCorners), kCorners.data(), GL_STATIC_DRAW);
  glEnableVertexAttribArray(0);
  glVertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, 0, nullptr);
  glBindBuffer(GL_ARRAY_BUFFER, box_faces_.get());
  glBufferData(GL_ARRAY_BUFFER, sizeof(kFaces), kFaces.data(), GL_STATIC_DRAW);
  glBindBuffer(GL_ARRAY_BUFFER, box_edges_.get());
  glBufferData(GL_ARRAY_BUFFER, sizeof(kEdges), kEdges.data(), GL_STATIC_DRAW);
  glBindVertexArray(0);

  try {
    surface_.emplace(deny_float_targets);
  } catch (const SurfaceUnavailable& e) {
    surface_unavailable_ = e.what();
  }
  glBindFramebuffer(GL_FRAMEBUFFER, 0);
  while (glGetError() != GL_NO_ERROR) {
    // A failed check leaves its errors behind; they are not the first frame's.
  }
}

void Renderer::upload_particles(const sph::v1::ParticleFrame& frame) {
  upload(GL_ARRAY_BUFFER, positions_, frame.positions());
  particle_count_ = frame.particle_count();
  has_speed_ = !frame.speed().empty();
  if (has_speed_) upload(GL_ARRAY_BUFFER, speeds_, frame.speed());
  particle_radius_m_ = frame.particle_radius();
  // Follows a rising maximum at once and a falling one slowly (a few seconds at 30 frames/s),
  // so that one fast splash does not make the colours flicker from frame to frame.
  const float frame_max = static_cast<float>(frame.stats().max_speed());
  if (std::isfinite(frame_max)) speed_scale_m_s_ = std::max(frame_max, 0.98f * speed_scale_m_s_);
  box_orientation_ = orientation_from_wire(frame.orientation());
  box_size_ = box_size_from_wire(frame.box_size());
}

void Renderer::upload_mesh(const sph::v1::MeshFrame& frame) {
  upload(GL_ARRAY_BUFFER, mesh_vertices_, frame.vertices());
  upload(GL_ARRAY_BUFFER, mesh_normals_, frame.normals());
  // The element buffer belongs to the VAO, so bind that first.
  glBindVertexArray(mesh_vao_.get());
  upload(GL_ELEMENT_ARRAY_BUFFER, mesh_index_buffer_, frame.indices());
  glBindVertexArray(0);
  mesh_indices_ = static_cast<GLsizei>(frame.triangle_count() * 3);
}

void Renderer::set_body_shapes(const std::vector<BodyModel>& bodies) {
  body_buffers_.clear();
  for (const BodyModel& b : bodies) {
    const TriangleSoup soup = body_triangles(b);
    BodyBuffers buffers{b.id, make_vertex_array(), make_buffer(), make_buffer(),
                        static_cast<GLsizei>(soup.positions.size())};
    glBindVertexArray(buffers.vao.get());
    // Vector3f is packed: three floats a vertex.
    glBindBuffer(GL_ARRAY_BUFFER, buffers.positions.get());
    glBufferData(GL_ARRAY_BUFFER, GLsizeiptr(soup.positions.size() * sizeof(Eigen::Vector3f)),
                 soup.positions.data(), GL_STATIC_DRAW);
    glEnableVertexAttribArray(0);
    glVertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, 0, nullptr);
    glBindBuffer(GL_ARRAY_BUFFER, buffers.normals.get());
    glBufferData(GL_ARRAY_BUFFER, GLsizeiptr(soup.normals.size() * sizeof(Eigen::Vector3f)),
                 soup.normals.data(), GL_STATIC_DRAW);
    glEnableVertexAttribArray(1);
    glVertexAttribPointer(1, 3, GL_FLOAT, GL_FALSE, 0, nullptr);
    body_buffers_.push_back(std::move(buffers));
  }
  glBindVertexArray(0);
}

void Renderer::draw_bodies(const DrawSettings& s, const Eigen::Matrix4f& view_projection) {
  if (!s.bodies || body_buffers_.empty()) return;
  glDisable(GL_BLEND);
  glDepthMask(GL_TRUE);
  glUseProgram(body_program_.get());
  const Eigen::Vector3f light = Eigen::Vector3f(-0.4f, 0.8f, 0.5f).normalized();
  glUniform3fv(body_light_, 1, light.data());
  for (const BodyModel& b : *s.bodies) {
    const auto it = std::find_if(body_buffers_.begin(), body_buffers_.end(),
                                 [&](const BodyBuffers& buf) { return buf.id == b.id; });
    if (it == body_buffers_.end() || it->vertices == 0) continue;
    // The buffers hold the scaled shape: the model matrix is the pose alone.
    BodyModel unscaled_pose = b;
    unscaled_pose.scale = 1;
    const Eigen::Affine3f model = body_to_world(unscaled_pose, box_orientation_);
    const Eigen::Matrix4f mvp = view_projection * model.matrix();
    const Eigen::Matrix3f rotation = model.linear();
    glUniformMatrix4fv(body_mvp_, 1, GL_FALSE, mvp.data());
    glUniformMatrix3fv(body_rotation_, 1, GL_FALSE, rotation.data());
    const float* colour = b.id == s.dragged_body  ? kDraggedBodyColour
                          : b.kind == "kinematic" ? kKinematicBodyColour
                          : b.kind == "dynamic"   ? kDynamicBodyColour
                                                  : kStaticBodyColour;
    glUniform3fv(body_colour_, 1, colour);
    glBindVertexArray(it->vao.get());
    glDrawArrays(GL_TRIANGLES, 0, it->vertices);
  }
}

void Renderer::draw(const DrawSettings& s) {
  using Clock = std::chrono::steady_clock;
  Clock::time_point mark{}, start{};
  if (pass_times_) {
    glFinish();
    start = mark = Clock::now();
  }
  const PassDone pass_done = [&](const char* name) {
    if (!pass_times_) return;
    glFinish();
    const auto now = Clock::now();
    pass_times_->add(name, std::chrono::duration<double, std::milli>(now - mark).count());
    mark = now;
  };

  const Eigen::Matrix4f view_projection = s.projection * s.view;
  bool drawn = false;
  if (s.mode == DrawMode::surface && surface_) {
    try {
      draw_surface(s, view_projection, pass_done);
      drawn = true;
    } catch (const SurfaceUnavailable& e) {
      // Targets the size of a new window may be refused: the surface mode goes, and this frame
      // is drawn as particles.
      surface_.reset();
      surface_unavailable_ = e.what();
      glBindFramebuffer(GL_FRAMEBUFFER, 0);
    }
  }
  if (!drawn) {
    glViewport(0, 0, s.viewport_width, s.viewport_height);
    clear_scene();
    // Opaque things first, then the see-through ones over them.
    if (s.show_particles) draw_particles(s, view_projection);
    pass_done("sprites");
    draw_bodies(s, view_projection);
    pass_done("bodies");
    if (s.mode == DrawMode::mesh) {
      draw_mesh(view_projection);
      pass_done("mesh");
    }
    draw_box(view_projection);
    pass_done("box");
  }
  glBindVertexArray(0);
  if (pass_times_)
    pass_times_->add("total",
                     std::chrono::duration<double, std::milli>(Clock::now() - start).count());
}

void Renderer::clear_scene() {
  glClearColor(kBackgroundColour[0], kBackgroundColour[1], kBackgroundColour[2],
               kBackgroundColour[3]);
  glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
  glEnable(GL_DEPTH_TEST);
  glDepthFunc(GL_LEQUAL);
  glDisable(GL_CULL_FACE);
}

void Renderer::draw_surface(const DrawSettings& s, const Eigen::Matrix4f& view_projection,
                            const PassDone& pass_done) {
  SurfaceInputs in;
  in.view = s.view;
  in.projection = s.projection;
  in.width = s.viewport_width;
  in.height = s.viewport_height;
  in.particle_vao = particle_vao_.get();
  in.particle_count = static_cast<GLsizei>(particle_count_);
  in.style = to_world(s.surface, particle_radius_m_);
  surface_->draw(
      in,
      [&] {
        clear_scene();
        draw_bodies(s, view_projection);
        draw_box(view_projection);
      },
      pass_done);
  // Edges in front of the water over it; those behind show through it in the scene copy.
  draw_box(view_projection, false);
  pass_done("edges");
}

void Renderer::draw_particles(const DrawSettings& s, const Eigen::Matrix4f& view_projection) {
  if (particle_count_ == 0) return;
  glEnable(GL_PROGRAM_POINT_SIZE);
  glDisable(GL_BLEND);
  glDepthMask(GL_TRUE);
  glUseProgram(particle_program_.get());
  glUniformMatrix4fv(particle_view_projection_, 1, GL_FALSE, view_projection.data());
  glUniform1f(particle_radius_, particle_radius_m_);
  glUniform1f(particle_pixel_scale_, s.projection(1, 1) * static_cast<float>(s.viewport_height));
  const float hottest = s.speed_scale > 0 ? s.speed_scale : speed_scale_m_s_;
  glUniform1f(particle_speed_scale_, has_speed_ && hottest > 0 ? 1.0f / hottest : 0.0f);
  glBindVertexArray(particle_vao_.get());
  // Without a speed array the attribute reads the constant 0: plain blue.
  if (has_speed_) {
    glEnableVertexAttribArray(1);
  } else {
    glDisableVertexAttribArray(1);
    glVertexAttrib1f(1, 0.0f);
  }
  glDrawArrays(GL_POINTS, 0, static_cast<GLsizei>(particle_count_));
}

void Renderer::draw_mesh(const Eigen::Matrix4f& view_projection) {
  if (mesh_indices_ == 0) return;
  glEnable(GL_BLEND);
  glBlendFunc(GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA);
  glDepthMask(GL_TRUE);
  glUseProgram(mesh_program_.get());
  glUniformMatrix4fv(mesh_view_projection_, 1, GL_FALSE, view_projection.data());
  const Eigen::Vector3f light = Eigen::Vector3f(-0.4f, 0.8f, 0.5f).normalized();
  glUniform3fv(mesh_light_, 1, light.data());
  glBindVertexArray(mesh_vao_.get());
  glDrawElements(GL_TRIANGLES, mesh_indices_, GL_UNSIGNED_INT, nullptr);
}

void Renderer::draw_box(const Eigen::Matrix4f& view_projection, bool faces) {
  // The unit cube [-1, 1]^3 scaled to half the edge lengths, turned by the frame's orientation.
  Eigen::Affine3f model = Eigen::Affine3f::Identity();
  model.rotate(box_orientation_);
  model.scale(0.5f * box_size_);
  const Eigen::Matrix4f mvp = view_projection * model.matrix();
  glUseProgram(box_program_.get());
  glUniformMatrix4fv(box_mvp_, 1, GL_FALSE, mvp.data());
  glBindVertexArray(box_vao_.get());

  // Faces: a faint glass tint, not hiding what is inside or behind, writing no depth.
  if (faces) {
    glEnable(GL_BLEND);
    glBlendFunc(GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA);
    glDepthMask(GL_FALSE);
    glUniform4f(box_tint_, 0.55f, 0.7f, 0.9f, 0.08f);
    glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, box_faces_.get());
    glDrawElements(GL_TRIANGLES, static_cast<GLsizei>(kFaces.size()), GL_UNSIGNED_BYTE, nullptr);
  }

  // Edges: solid, hidden only behind particles.
  glDisable(GL_BLEND);
  glDepthMask(GL_TRUE);
  glUniform4fv(box_tint_, 1, kEdgeColour);
  glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, box_edges_.get());
  // Two pixels wide: allowed in a core context that is not forward-compatible (we ask for none).
  glLineWidth(2.0f);
  glDrawElements(GL_LINES, static_cast<GLsizei>(kEdges.size()), GL_UNSIGNED_BYTE, nullptr);
  glLineWidth(1.0f);
}

}  // namespace sph::viewer
