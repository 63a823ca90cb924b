// The original program's panel as a model without a window: six sliders whose ranges and values
// come from the server's State, so the viewer can never send an out-of-range value, and which
// follow changes made elsewhere (another viewer, sphctl) through the state topic. It reads the
// generated State message (sph.pb.h) directly: the generated types are part of sph_common's
// public interface, and the viewer knows the parameters only from them, never from a table.
//
// One drag of a slider sends one "set" command with the value where it was released; while the
// user holds a slider, states from elsewhere move the other sliders but not that one; after the
// release the slider shows the value sent until the server's reply confirms or refuses it.
//
// A parameter of kind "choice" (the pressure solver) is a control of the same model, drawn as a
// combo box of its names (ParameterState.choices); one pick is one "set". A parameter that acts in
// some solvers only (ParameterState.solvers: Müller's stiffness, DFSPH's tolerances) is enabled
// only while the server runs one of them; display_order() puts the running solver's own controls
// where the seed's Stiffness slider stood and the others' after them, greyed out
// (tests/viewer/slider_model_test.cpp).
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "sph.pb.h"

namespace sph::viewer {

// A slider of the panel: which parameter of the server's table it drives and how it is labelled.
struct SliderSpec {
  std::string parameter;
  std::string label;
};

// The solver choice, then the original program's sliders in its order (viscosity, stiffness,
// surface tension, Particles, Timestep, Rotation Speed) with DFSPH's own controls beside stiffness,
// then the walls' slip (0 no slip .. 1 free slip), which the original program did not have.
std::vector<SliderSpec> default_sliders();

struct Slider {
  SliderSpec spec;
  bool known = false;  // the server's state lists this parameter
  std::string unit;
  std::string kind;                  // "real", "integer", "bool" or "choice"
  std::vector<std::string> choices;  // kind "choice": the names, the value is an index
  std::vector<std::string> solvers;  // the solvers it acts in; empty: every solver
  bool applies = true;  // the server's running solver is among `solvers` (or it names none)
  double min = 0;
  double max = 1;
  double value = 0;  // in effect on the server
  bool needs_restart = false;
  std::optional<double> server_pending;  // set on the server, waits for Restart
  std::optional<double> sent;            // sent by this viewer, no reply yet
  bool editing = false;                  // the user holds the slider
  double shown = 0;                      // what the slider draws
  std::string error;                     // the server's refusal of our last set, if any

  // Large ranges that start above zero (stiffness 1..1e7, time step 1e-5..0.02) are only usable
  // on a logarithmic scale.
  bool logarithmic() const { return min > 0 && max / min >= 1000; }
  // A value that waits for Restart, whether confirmed by the server or just sent.
  bool pending() const;
  // The name of a choice's shown value, "" when it is not one.
  std::string shown_choice() const;
};

// A parameter change for the command client to send: exactly one per committed drag.
struct SetRequest {
  std::string parameter;
  double value;
};

// Where a state came from. Only a reply speaks for this client: the published state goes to every
// client alike, so its may_steer says nothing about us (a watch-only key must stay read-only).
enum class StateSource { reply, published };

class SliderModel {
 public:
  explicit SliderModel(std::vector<SliderSpec> specs = default_sliders());

  // Applies a state from the state topic or a reply. States older than the last one applied are
  // stale (the clone pattern: a reply can overtake a published state or fall behind one) and
  // ignored; returns whether it was applied.
  bool apply_state(const sph::v1::State& state, StateSource source = StateSource::reply);
  // Takes a state whatever its revision: the first one from a server after (re)connecting, since
  // a restarted server counts its revisions from zero again.
  void reset_state(const sph::v1::State& state, StateSource source = StateSource::reply);
  // The reply to a set command we sent for `parameter` arrived (ok, or refused with `error`).
  // On refusal the slider goes back to the server's value (the reply's state) and keeps the
  // server's message to show. A timeout without reply passes no state.
  void set_replied(const std::string& parameter, bool ok, const std::string& error,
                   const sph::v1::State* state);

  // The user moves slider i to `value`: the shown value becomes the nearest allowed value
  // (clamped to [min, max], whole for integers, 0/1 for switches, an index of its names for
  // choices). Returns it. Ignored when the slider is not enabled().
  double edit(std::size_t i, double value);
  // The user released slider i: one SetRequest when the shown value differs from the server's
  // value (or pending value), none otherwise.
  std::optional<SetRequest> commit(std::size_t i);

  const std::vector<Slider>& sliders() const { return sliders_; }
  const Slider& slider(std::size_t i) const { return sliders_.at(i); }
  std::optional<std::size_t> index_of(const std::string& parameter) const;
  // Slider i takes input: a state described it, this client may steer, and it acts in the
  // running solver.
  bool enabled(std::size_t i) const;
  // Why slider i is greyed out, for its tooltip; "" when it is enabled.
  std::string disabled_reason(std::size_t i) const;
  // The order the panel draws the sliders in: the specs' order, except that the sliders of one
  // solver only stand together where the first of them is listed, those that apply first.
  std::vector<std::size_t> display_order() const;
  // The pressure solver the server runs (the name of its "solver" value), "" when its state names
  // none.
  const std::string& solver() const { return solver_; }
  // No state yet, no reply yet, or the server says this client may only watch.
  bool read_only() const { return !has_state_ || !may_steer_; }
  bool has_state() const { return has_state_; }
  // A reply came, so read_only() says what the server allows this client (before it, it says
  // only that nothing is known yet).
  bool replied() const { return replied_; }
  std::uint64_t revision() const { return revision_; }
  bool paused() const { return paused_; }

 private:
  void take(const sph::v1::State& state, StateSource source);
  void refresh_shown(Slider& s) const;
  double allowed_value(const Slider& s, double value) const;

  std::vector<Slider> sliders_;
  bool has_state_ = false;
  bool may_steer_ = false;  // from the last reply; false until one came
  bool replied_ = false;
  bool paused_ = false;
  std::uint64_t revision_ = 0;
  std::string solver_;
};

}  // namespace sph::viewer
