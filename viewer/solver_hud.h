// The HUD's lines about the pressure solver that took the last step (StepStats.solver), without a
// window so that tests read them: for DFSPH (Bender & Koschier 2017) its iterations per step, the
// errors its last solves reached against the tolerances in effect, and the solves the iteration
// cap stopped; for Müller's weakly compressible solver its stiffness and the sound speed sqrt(k)
// that bounds its step. A frame that names no solver (an older server) gives no lines.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "slider_model.h"
#include "sph.pb.h"

namespace sph::viewer {

struct HudLine {
  std::string text;
  bool warning = false;  // drawn in the warning colour (a solve stopped by the iteration cap)
};

// Tolerances, cap and stiffness come from the model's sliders (the server's state); one the model
// does not know is left out of the line.
std::vector<HudLine> solver_hud_lines(const sph::v1::StepStats& stats, const SliderModel& model);

// The HUD's line about the solid bodies of a frame with `bodies` of them (none without): the
// fluid particles inside a body after the step (a warning when any: the boundary must hold them
// off, docs/design.md "Solid bodies"), and those the step put back out of one, with the deepest.
std::optional<HudLine> body_hud_line(const sph::v1::StepStats& stats, int bodies);

}  // namespace sph::viewer
