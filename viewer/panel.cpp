#include "panel.h"

#include <imgui.h>

#include <algorithm>
#include <string>

#include "solver_hud.h"

namespace sph::viewer {
namespace {

constexpr ImGuiWindowFlags kOverlayFlags =
    ImGuiWindowFlags_NoDecoration | ImGuiWindowFlags_AlwaysAutoResize |
    ImGuiWindowFlags_NoSavedSettings | ImGuiWindowFlags_NoFocusOnAppearing | ImGuiWindowFlags_NoNav;

ImVec4 connection_colour(ConnectionState state) {
  switch (state) {
    case ConnectionState::connected:
      return {0.45f, 0.9f, 0.45f, 1};
    case ConnectionState::connecting:
      return {0.95f, 0.8f, 0.3f, 1};
    case ConnectionState::disconnected:
      return {0.95f, 0.35f, 0.3f, 1};
  }
  return {1, 1, 1, 1};
}

// "%.4g" shows 1e-05 and 20000 alike without losing the small time steps.
const char* slider_format(const Slider& s) {
  return s.kind == "real" ? "%.4g" : "%.0f";
}

// What the server does when the solver is switched while it runs (Simulation::set_parameters:
// `solver` takes effect at the next step, the particles stay; tests/server/command_handler_test.cpp
// and tests/viewer/session_e2e_test.cpp guard it).
constexpr const char* kSolverSwitchNote =
    "switching keeps the particles, their velocities and the time;\n"
    "the next step uses the other solver (Restart rebuilds the scene)";

// A choice (the pressure solver) as a combo box of its names: one pick sends one set.
void draw_choice(ViewerSession& session, std::size_t i, const std::string& label) {
  const Slider& s = session.sliders().slider(i);
  const std::string preview = s.known ? s.shown_choice() : "waiting for the server";
  if (ImGui::BeginCombo(label.c_str(), preview.c_str())) {
    for (std::size_t k = 0; k < s.choices.size(); ++k) {
      const bool selected = double(k) == s.shown;
      if (ImGui::Selectable(s.choices[k].c_str(), selected)) {
        session.sliders().edit(i, double(k));
        session.commit_slider(i);
      }
      if (selected) ImGui::SetItemDefaultFocus();
    }
    ImGui::EndCombo();
  }
}

void draw_slider(ViewerSession& session, std::size_t i) {
  const SliderModel& model = session.sliders();
  const Slider& s = model.slider(i);
  std::string label = s.spec.label;
  if (!s.unit.empty()) label += " (" + s.unit + ")";
  label += "##" + s.spec.parameter;
  const bool enabled = model.enabled(i);
  ImGui::BeginDisabled(!enabled);
  if (s.kind == "choice") {
    draw_choice(session, i, label);
  } else {
    double value = s.shown;
    ImGuiSliderFlags flags = ImGuiSliderFlags_AlwaysClamp;
    if (s.logarithmic()) flags |= ImGuiSliderFlags_Logarithmic;
    // Until the server has described the parameter there is no range to offer.
    const char* format = s.known ? slider_format(s) : "waiting for the server";
    if (ImGui::SliderScalar(label.c_str(), ImGuiDataType_Double, &value, &s.min, &s.max, format,
                            flags))
      session.sliders().edit(i, value);
    // One command per drag: sent when the slider is let go (or typed input is confirmed).
    if (ImGui::IsItemDeactivatedAfterEdit()) session.commit_slider(i);
  }
  ImGui::EndDisabled();
  if (!enabled && ImGui::IsItemHovered(ImGuiHoveredFlags_AllowWhenDisabled))
    ImGui::SetTooltip("%s", model.disabled_reason(i).c_str());
  if (s.spec.parameter == "solver") ImGui::TextDisabled("%s", kSolverSwitchNote);
  if (s.pending()) {
    ImGui::TextColored({0.95f, 0.8f, 0.3f, 1}, "  pending restart (running with %.4g)", s.value);
  }
  if (!s.error.empty()) ImGui::TextColored({0.95f, 0.35f, 0.3f, 1}, "  %s", s.error.c_str());
}

// The water surface's settings, with the lengths they come to at the frames' particle spacing.
void draw_surface_settings(SurfaceStyle& style, float particle_radius) {
  const SurfaceWorldStyle w = to_world(style, particle_radius);
  ImGui::TextDisabled("lengths in particle spacings (%.3g m)", w.spacing);
  ImGui::SliderFloat("sphere size (radii)", &style.sphere_scale, 0.5f, 3.0f, "%.2f");
  ImGui::SliderFloat("smoothing radius", &style.smoothing_radius, 0.0f, 6.0f, "%.2f");
  ImGui::SliderInt("smoothing iterations", &style.smoothing_iterations, 0, 10);
  ImGui::SliderFloat("depth range", &style.depth_range, 0.05f, 5.0f, "%.2f");
  ImGui::ColorEdit3("water colour", style.colour.data());
  ImGui::SliderFloat("absorption (per spacing)", &style.absorption, 0.0f, 3.0f, "%.3f",
                     ImGuiSliderFlags_Logarithmic);
  ImGui::SliderFloat("refraction", &style.refraction, 0.0f, 2.0f, "%.2f");
  if (ImGui::Button("Surface defaults")) style = SurfaceStyle{};
}

}  // namespace

void draw_connection_banner(const ViewerSession& session, ConnectionState state) {
  // Nothing to see yet, or what is seen is old: say so in the middle of the picture.
  if (state == ConnectionState::connected && session.particles()) return;
  const char* text = state == ConnectionState::disconnected
                         ? "disconnected - waiting for the server"
                     : state == ConnectionState::connecting ? "connecting..."
                                                            : "connected - waiting for frames";
  const ImGuiIO& io = ImGui::GetIO();
  ImGui::SetNextWindowPos({io.DisplaySize.x * 0.5f, io.DisplaySize.y * 0.5f}, ImGuiCond_Always,
                          {0.5f, 0.5f});
  ImGui::SetNextWindowBgAlpha(0.6f);
  ImGui::Begin("Connection", nullptr, kOverlayFlags);
  ImGui::TextColored(connection_colour(state), "%s", text);
  ImGui::TextDisabled("%s", session.settings().pub_endpoint.c_str());
  ImGui::End();
}

void draw_hud(const ViewerSession& session, const HudInputs& in) {
  ImGui::SetNextWindowPos({10, 10}, ImGuiCond_Always);
  ImGui::SetNextWindowBgAlpha(0.45f);
  ImGui::Begin("HUD", nullptr, kOverlayFlags);
  ImGui::TextColored(connection_colour(in.connection), "%s",
                     std::string(to_string(in.connection)).c_str());
  if (session.sliders().has_state() && session.sliders().paused()) {
    ImGui::SameLine();
    ImGui::TextColored({0.95f, 0.8f, 0.3f, 1}, "paused");
  }
  ImGui::Text("FPS          %.1f", in.fps);
  if (const auto* f = session.particles()) {
    const auto& st = f->stats();
    ImGui::Text("Stopwatch    %.2f ms", st.update_ms());
    ImGui::Text("Particles    %u", f->particle_count());
    ImGui::Text("Sim time     %.3f s", f->sim_time());
    ImGui::Text("dt           %.3g s (%u sub-steps)", st.dt(), st.substeps());
    ImGui::Text("Density err  %.2f %% mean, %.2f %% max", 100 * st.density_error_mean(),
                100 * st.density_error_max());
    auto lines = solver_hud_lines(st, session.sliders());
    if (auto line = body_hud_line(st, f->bodies_size())) lines.push_back(*line);
    for (const HudLine& line : lines) {
      if (line.warning)
        ImGui::TextColored({0.95f, 0.5f, 0.3f, 1}, "%s", line.text.c_str());
      else
        ImGui::TextUnformatted(line.text.c_str());
    }
  } else {
    ImGui::TextDisabled("no particle frame yet");
  }
  ImGui::Text("Camera       X %.2f  Y %.2f  Z %.2f m", in.camera_from_centre.x(),
              in.camera_from_centre.y(), in.camera_from_centre.z());
  ImGui::Text("Drawing      %s (Tab)", std::string(to_string(in.mode)).c_str());
  if (in.speed_scale > 0) ImGui::Text("Colour       blue 0 .. white %.2f m/s", in.speed_scale);
  const LinkStats& link = session.link();
  ImGui::Text("Received     %.2f MB/s, %llu frames missed", link.bytes_per_second / 1e6,
              static_cast<unsigned long long>(link.frames_missed));
  ImGui::Text("Frames       %s, every %d%s", link.compact ? "compact" : "float32", link.divider,
              link.compact && session.frame_choice().auto_rate ? " (auto)" : "");
  if (!link.note.empty()) ImGui::TextColored({0.95f, 0.8f, 0.3f, 1}, "%s", link.note.c_str());
  // Messages the subscriber refused (another protocol version, a corrupt compact frame): the count
  // and the latest reason, so that a mismatched server is named rather than shown as silence.
  if (session.dropped_messages() > 0)
    ImGui::TextColored({0.95f, 0.5f, 0.3f, 1}, "Refused      %llu messages: %s",
                       static_cast<unsigned long long>(session.dropped_messages()),
                       session.last_drop_reason().c_str());
  ImGui::End();
}

DisplayToggles draw_panel(ViewerSession& session, DisplayToggles t,
                          const DrawModeSupport& support) {
  const ImGuiIO& io = ImGui::GetIO();
  ImGui::SetNextWindowPos({io.DisplaySize.x - 10, 10}, ImGuiCond_Always, {1, 0});
  ImGui::SetNextWindowBgAlpha(0.6f);
  ImGui::Begin("Fluid", nullptr, kOverlayFlags);
  const SliderModel& model = session.sliders();
  if (model.has_state() && model.read_only())
    ImGui::TextColored({0.95f, 0.8f, 0.3f, 1}, "watch only: this server does not take changes");
  ImGui::PushItemWidth(220);
  ImGui::BeginDisabled(model.read_only());
  for (std::size_t i : model.display_order()) draw_slider(session, i);
  if (ImGui::Button("Restart")) session.restart();
  ImGui::SameLine();
  if (ImGui::Button(model.paused() ? "Resume (Space)" : "Pause (Space)")) session.toggle_pause();
  ImGui::EndDisabled();
  ImGui::PopItemWidth();
  if (!session.last_command_error().empty())
    ImGui::TextColored({0.95f, 0.35f, 0.3f, 1}, "%s", session.last_command_error().c_str());
  ImGui::Separator();
  ImGui::TextUnformatted("Draw (Tab cycles)");
  for (DrawMode m : kDrawModes) {
    ImGui::SameLine();
    ImGui::BeginDisabled(!support.can_draw(m));
    if (ImGui::RadioButton(std::string(to_string(m)).c_str(), t.mode == m)) t.mode = m;
    ImGui::EndDisabled();
  }
  if (!support.surface) ImGui::TextDisabled("this GPU cannot draw the surface mode");
  if (t.mode == DrawMode::surface) {
    const auto* frame = session.particles();
    ImGui::PushItemWidth(160);
    draw_surface_settings(t.surface, frame ? frame->particle_radius() : 0.0f);
    ImGui::PopItemWidth();
  } else {
    ImGui::Checkbox(t.mode == DrawMode::mesh ? "Particles under the mesh" : "Particles",
                    &t.show_particles);
    ImGui::SameLine();
    ImGui::Checkbox("Colour by speed", &t.colour_by_speed);
  }
  ImGui::End();
  return t;
}

void draw_bodies_panel(const ViewerSession& session, std::uint32_t dragged) {
  const auto& bodies = session.bodies();
  if (bodies.empty()) return;
  const ImGuiIO& io = ImGui::GetIO();
  ImGui::SetNextWindowPos({10, io.DisplaySize.y - 10}, ImGuiCond_Always, {0, 1});
  ImGui::SetNextWindowBgAlpha(0.6f);
  ImGui::Begin("Bodies", nullptr, kOverlayFlags);
  ImGui::TextUnformatted("Bodies");
  if (ImGui::BeginTable("bodies", 4, ImGuiTableFlags_SizingFixedFit | ImGuiTableFlags_RowBg)) {
    for (const char* heading : {"id", "shape", "kind", "position (m, box frame)"})
      ImGui::TableSetupColumn(heading);
    ImGui::TableHeadersRow();
    for (const BodyModel& b : bodies) {
      ImGui::TableNextRow();
      ImGui::TableNextColumn();
      ImGui::Text("%s%u", b.id == dragged ? "> " : "", b.id);
      ImGui::TableNextColumn();
      ImGui::TextUnformatted(b.shape.c_str());
      ImGui::TableNextColumn();
      ImGui::TextUnformatted(b.kind.c_str());
      ImGui::TableNextColumn();
      ImGui::Text("%6.3f %6.3f %6.3f", b.position.x(), b.position.y(), b.position.z());
    }
    ImGui::EndTable();
  }
  const bool movable =
      std::any_of(bodies.begin(), bodies.end(), [](const BodyModel& b) { return b.movable(); });
  if (!session.may_steer())
    ImGui::TextColored({0.95f, 0.8f, 0.3f, 1},
                       "this viewer may only watch: bodies cannot be dragged");
  else if (movable)
    ImGui::TextDisabled("drag a kinematic or dynamic body with the left mouse button");
  else
    ImGui::TextDisabled("static bodies only: nothing to drag");
  ImGui::End();
}

}  // namespace sph::viewer
