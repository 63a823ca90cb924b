// The Dear ImGui windows: the original program's HUD (FPS, "Stopwatch", particle count, camera position
// relative to the cube's centre, plus simulated time, dt, density error and connection state) and
// the original program's panel (six sliders, Restart, pause, display toggles). Called between ImGui::NewFrame
// and ImGui::Render; all decisions about values live in SliderModel / ViewerSession.
#pragma once

#include <Eigen/Core>

#include "viewer_session.h"

namespace sph::viewer {

struct DisplayToggles {
  bool show_particles = true;
  bool show_mesh = false;
  bool colour_by_speed = false;
};

struct HudInputs {
  float fps = 0;
  Eigen::Vector3f camera_from_centre = Eigen::Vector3f::Zero();  // m
  ConnectionState connection = ConnectionState::connecting;
  float speed_scale = 0;  // m/s drawn white when colouring by speed, 0 when not colouring
};

void draw_hud(const ViewerSession& session, const HudInputs& inputs);

// A notice in the middle of the picture while nothing has arrived or the server has gone.
void draw_connection_banner(const ViewerSession& session, ConnectionState state);

// Returns the toggles after the user's clicks (the caller applies them to the session).
DisplayToggles draw_panel(ViewerSession& session, DisplayToggles toggles);

}  // namespace sph::viewer
