// The Dear ImGui windows: the original program's HUD (FPS, "Stopwatch", particle count, camera
// position relative to the cube's centre, plus simulated time, dt, density error and connection
// state, and the pressure solver's iterations and errors: solver_hud.h) and the original program's
// panel (the solver choice, the six sliders with the running solver's own controls in the
// stiffness slider's place and the other solver's greyed out, Restart, pause, the drawing mode and
// its settings). Called between ImGui::NewFrame and ImGui::Render; all decisions about values live
// in SliderModel / ViewerSession.
#pragma once

#include <Eigen/Core>

#include "draw_mode.h"
#include "surface_style.h"
#include "viewer_session.h"

namespace sph::viewer {

struct DisplayToggles {
  DrawMode mode = DrawMode::particles;
  bool show_particles = true;  // in the particles mode, and under the mesh in the mesh mode
  bool colour_by_speed = false;
  SurfaceStyle surface;
};

struct HudInputs {
  float fps = 0;
  Eigen::Vector3f camera_from_centre = Eigen::Vector3f::Zero();  // m
  ConnectionState connection = ConnectionState::connecting;
  float speed_scale = 0;  // m/s drawn white when colouring by speed, 0 when not colouring
  DrawMode mode = DrawMode::particles;
};

void draw_hud(const ViewerSession& session, const HudInputs& inputs);

// A notice in the middle of the picture while nothing has arrived or the server has gone.
void draw_connection_banner(const ViewerSession& session, ConnectionState state);

// Returns the toggles after the user's clicks (the caller applies them to the session). Modes the
// GPU cannot draw are shown but cannot be chosen.
DisplayToggles draw_panel(ViewerSession& session, DisplayToggles toggles,
                          const DrawModeSupport& support);

// The solid bodies (bottom left, only when there are any): id, shape, kind and position (box
// frame) of each, the one being dragged (`dragged`, 0: none) marked, and how to drag, or why
// this viewer cannot.
void draw_bodies_panel(const ViewerSession& session, std::uint32_t dragged);

}  // namespace sph::viewer
