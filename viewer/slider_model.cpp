#include "slider_model.h"

#include <algorithm>
#include <cmath>

namespace sph::viewer {

std::vector<SliderSpec> default_sliders() {
  return {{"solver", "Solver"},
          {"viscosity", "Viscosity"},
          {"stiffness", "Stiffness"},
          {"dfsph_density_tolerance", "Density tolerance"},
          {"dfsph_divergence_tolerance", "Divergence tolerance"},
          {"dfsph_max_iterations", "Iteration cap"},
          {"surface_tension", "Surface tension"},
          {"particle_count", "Particles"},
          {"time_step", "Timestep"},
          {"rotation_speed", "Rotation Speed"},
          {"wall_slip", "Wall slip"}};
}

bool Slider::pending() const {
  if (!needs_restart) return false;
  if (sent) return *sent != value;
  return server_pending.has_value();
}

std::string Slider::shown_choice() const {
  if (shown < 0 || shown >= double(choices.size()) || shown != std::floor(shown)) return {};
  return choices[std::size_t(shown)];
}

SliderModel::SliderModel(std::vector<SliderSpec> specs) {
  sliders_.reserve(specs.size());
  for (auto& spec : specs) {
    Slider s;
    s.spec = std::move(spec);
    sliders_.push_back(std::move(s));
  }
}

std::optional<std::size_t> SliderModel::index_of(const std::string& parameter) const {
  for (std::size_t i = 0; i < sliders_.size(); ++i)
    if (sliders_[i].spec.parameter == parameter) return i;
  return std::nullopt;
}

bool SliderModel::apply_state(const sph::v1::State& state, StateSource source) {
  if (has_state_ && state.revision() < revision_) {
    // Stale values, but a reply still tells this client's role.
    if (source == StateSource::reply) may_steer_ = state.may_steer(), replied_ = true;
    return false;
  }
  take(state, source);
  return true;
}

void SliderModel::reset_state(const sph::v1::State& state, StateSource source) {
  take(state, source);
}

void SliderModel::set_replied(const std::string& parameter, bool ok, const std::string& error,
                              const sph::v1::State* state) {
  if (auto i = index_of(parameter)) {
    sliders_[*i].sent.reset();
    sliders_[*i].error = ok ? std::string() : error;
  }
  // A refused set leaves the server unchanged, so its state puts the slider back; an accepted one
  // carries the new value (or pending value) and makes it the shown one.
  if (state && state->parameters_size() > 0) apply_state(*state, StateSource::reply);
  for (auto& s : sliders_) refresh_shown(s);
}

void SliderModel::take(const sph::v1::State& state, StateSource source) {
  has_state_ = true;
  if (source == StateSource::reply) may_steer_ = state.may_steer(), replied_ = true;
  paused_ = state.paused();
  revision_ = state.revision();
  // The running solver: the name of the "solver" parameter's value among its choices.
  solver_.clear();
  for (const auto& p : state.parameters()) {
    if (p.name() != "solver") continue;
    const double v = p.value();
    if (v >= 0 && v < double(p.choices_size()) && v == std::floor(v)) solver_ = p.choices(int(v));
    break;
  }
  for (auto& s : sliders_) {
    s.known = false;
    s.choices.clear();
    s.solvers.clear();
    for (const auto& p : state.parameters()) {
      if (p.name() != s.spec.parameter) continue;
      // A server must not describe an empty or inverted range; such an entry is left unknown so
      // the slider stays disabled rather than offering values the server would refuse.
      if (!std::isfinite(p.min()) || !std::isfinite(p.max()) || p.min() > p.max()) break;
      s.known = true;
      s.unit = p.unit();
      s.kind = p.kind();
      s.min = p.min();
      s.max = p.max();
      s.value = p.value();
      s.needs_restart = p.needs_restart();
      s.choices.assign(p.choices().begin(), p.choices().end());
      s.solvers.assign(p.solvers().begin(), p.solvers().end());
      if (p.has_pending())
        s.server_pending = p.pending_value();
      else
        s.server_pending.reset();
      break;
    }
    // A solver the server does not name (an older server) greys out nothing.
    s.applies = !s.known || s.solvers.empty() || solver_.empty() ||
                std::find(s.solvers.begin(), s.solvers.end(), solver_) != s.solvers.end();
    refresh_shown(s);
  }
}

bool SliderModel::enabled(std::size_t i) const {
  const Slider& s = sliders_.at(i);
  return !read_only() && s.known && s.applies;
}

std::string SliderModel::disabled_reason(std::size_t i) const {
  const Slider& s = sliders_.at(i);
  if (!has_state_) return "waiting for the server's state";
  if (!s.known) return "this server does not describe " + s.spec.parameter;
  if (!may_steer_) return "this client may only watch";
  if (!s.applies) {
    std::string names;
    for (const auto& n : s.solvers) names += (names.empty() ? "" : ", ") + n;
    return s.spec.label + " acts in the " + names + " solver only; the server runs " + solver_;
  }
  return {};
}

std::vector<std::size_t> SliderModel::display_order() const {
  std::vector<std::size_t> order, own, others;
  std::optional<std::size_t> slot;  // where the solver-specific group goes in `order`
  for (std::size_t i = 0; i < sliders_.size(); ++i) {
    if (sliders_[i].solvers.empty()) {
      order.push_back(i);
      continue;
    }
    if (!slot) slot = order.size();
    (sliders_[i].applies ? own : others).push_back(i);
  }
  if (slot) {
    own.insert(own.end(), others.begin(), others.end());
    order.insert(order.begin() + std::ptrdiff_t(*slot), own.begin(), own.end());
  }
  return order;
}

void SliderModel::refresh_shown(Slider& s) const {
  // The user's hand wins while it holds the slider, then the value we sent until its reply.
  if (s.editing) {
    s.shown = allowed_value(s, s.shown);
    return;
  }
  if (s.sent)
    s.shown = *s.sent;
  else if (s.server_pending)
    s.shown = *s.server_pending;
  else
    s.shown = s.value;
  s.shown = allowed_value(s, s.shown);
}

double SliderModel::allowed_value(const Slider& s, double value) const {
  if (!std::isfinite(value)) value = s.value;
  if (s.kind == "integer") value = std::round(value);
  if (s.kind == "bool") value = value >= 0.5 ? 1.0 : 0.0;
  if (s.kind == "choice") {
    value = std::round(value);
    if (!s.choices.empty()) value = std::clamp(value, 0.0, double(s.choices.size() - 1));
  }
  value = std::clamp(value, s.min, s.max);
  // Rounding then clamping could leave a fraction when a bound itself is fractional; an integer
  // parameter's bounds come from the table as whole numbers, so the result stays whole.
  return value;
}

double SliderModel::edit(std::size_t i, double value) {
  Slider& s = sliders_.at(i);
  if (!enabled(i)) return s.shown;
  s.editing = true;
  s.shown = allowed_value(s, value);
  return s.shown;
}

std::optional<SetRequest> SliderModel::commit(std::size_t i) {
  Slider& s = sliders_.at(i);
  if (!s.editing) return std::nullopt;
  s.editing = false;
  if (read_only() || !s.known) {
    refresh_shown(s);
    return std::nullopt;
  }
  const double target = s.sent ? *s.sent : (s.server_pending ? *s.server_pending : s.value);
  if (s.shown == target) return std::nullopt;
  s.sent = s.shown;
  return SetRequest{s.spec.parameter, s.shown};
}

}  // namespace sph::viewer
