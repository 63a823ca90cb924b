// Small RAII owners for OpenGL objects and a shader program builder whose errors carry the
// driver's compile or link log. Needs a current GL 3.3 core context.
#pragma once

#include <GL/glcorearb.h>

#include <string>
#include <utility>

namespace sph::viewer {

// Owns one GL name; `Deleter` frees it. Movable, not copyable.
template <void (*Deleter)(GLuint)>
class GlName {
 public:
  GlName() = default;
  explicit GlName(GLuint name) : name_(name) {}
  ~GlName() {
    if (name_) Deleter(name_);
  }
  GlName(GlName&& other) noexcept : name_(std::exchange(other.name_, 0)) {}
  GlName& operator=(GlName&& other) noexcept {
    if (this != &other) {
      if (name_) Deleter(name_);
      name_ = std::exchange(other.name_, 0);
    }
    return *this;
  }
  GlName(const GlName&) = delete;
  GlName& operator=(const GlName&) = delete;
  GLuint get() const { return name_; }

 private:
  GLuint name_ = 0;
};

void delete_buffer(GLuint name);
void delete_vertex_array(GLuint name);
void delete_program(GLuint name);
void delete_texture(GLuint name);
void delete_framebuffer(GLuint name);
void delete_renderbuffer(GLuint name);

using GlBuffer = GlName<delete_buffer>;
using GlVertexArray = GlName<delete_vertex_array>;
using GlProgram = GlName<delete_program>;
using GlTexture = GlName<delete_texture>;
using GlFramebuffer = GlName<delete_framebuffer>;
using GlRenderbuffer = GlName<delete_renderbuffer>;

GlBuffer make_buffer();
GlVertexArray make_vertex_array();
GlTexture make_texture();
GlFramebuffer make_framebuffer();
GlRenderbuffer make_renderbuffer();

// Compiles and links a vertex and a fragment shader. Throws std::runtime_error with the
// driver's log, naming `what`, when either fails.
GlProgram build_program(const char* what, const char* vertex_source, const char* fragment_source);

// A uniform's location; throws when the linked program has no active uniform of that name (a
// typo would otherwise draw silently wrong).
GLint uniform_location(const GlProgram& program, const char* name);

}  // namespace sph::viewer
