# sph-viewer: SDL2 + OpenGL 3.3 + Dear ImGui. Added from the top level only when SDL2, OpenGL and
# imgui were found.
#
# sph_viewer_core holds what needs no window (slider model, camera maths, frame geometry, the
# network session, drawing modes, surface settings, pass timing), so tests link it and run
# headless; sph-viewer adds the GL renderer and UI.
add_library(sph_viewer_core STATIC
  bodies.cpp
  camera.cpp
  command_worker.cpp
  draw_mode.cpp
  frame_geometry.cpp
  pass_times.cpp
  slider_model.cpp
  solver_hud.cpp
  surface_style.cpp
  viewer_session.cpp)
target_include_directories(sph_viewer_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(sph_viewer_core PUBLIC sph_common sph_proto Eigen3::Eigen Threads::Threads)

pkg_check_modules(STB REQUIRED IMPORTED_TARGET stb)
if(TARGET OpenGL::OpenGL)
  set(_sph_gl OpenGL::OpenGL)  # GLVND: works with GLX (X11, Xvfb) and EGL (offscreen) contexts
else()
  set(_sph_gl OpenGL::GL)
endif()

add_executable(sph-viewer
  main.cpp
  gl_program.cpp
  renderer.cpp
  panel.cpp
  screenshot.cpp
  sdl_window.cpp
  surface_renderer.cpp)
# Core-profile entry points are called directly (Linux GL libraries export them).
target_compile_definitions(sph-viewer PRIVATE GL_GLEXT_PROTOTYPES=1)
target_link_libraries(sph-viewer PRIVATE sph_viewer_core SDL2::SDL2 ${_sph_gl} PkgConfig::IMGUI
                      PkgConfig::STB)
