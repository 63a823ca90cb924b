// Everything the viewer knows about its server, without a window: the subscription (topics follow
// the display toggles, so the server builds meshes only while someone shows them), the command
// worker, the slider model, the latest frames and the connection state. The render loop calls
// update() once a frame; tests drive the same class against a real sph-server.
//
// Late joining follows the clone pattern (docs/design.md): subscribe first, then ask for the state.
// Reconnecting needs no new sockets (ZeroMQ reconnects and re-sends the subscriptions); the
// session notices silence, asks for the state until a server answers, and takes the first answer
// as the new truth (a restarted server counts its revisions from zero).
#pragma once

#include <chrono>
#include <cstdint>
#include <memory>
#include <optional>
#include <set>
#include <string>
#include <zmq.hpp>

#include "bodies.h"
#include "client.h"
#include "command_worker.h"
#include "draw_mode.h"
#include "security.h"
#include "slider_model.h"
#include "sph.pb.h"

namespace sph::viewer {

enum class ConnectionState {
  connecting,    // nothing heard from a server yet
  connected,     // heard within the silence limit
  disconnected,  // heard before, silent since
};
std::string_view to_string(ConnectionState state);

// The topics for the display toggles: always the state; one particle topic (with speeds only when
// colouring by speed, so plain viewers do not pay for them); the mesh only while it is shown.
std::set<std::string> viewer_topics(bool mesh_visible, bool colour_by_speed);
// The same for a drawing mode: the mesh topic in the mesh mode only; the surface mode draws from
// positions alone, so it takes no speeds even while colouring by speed is chosen.
std::set<std::string> viewer_topics(DrawMode mode, bool colour_by_speed);

// How the particle frames travel: float32 (exact) or compact (common/compact_codec.h), and for
// compact frames every Nth published frame (net::kCompactDividers). With auto_rate the session
// lowers what it asks for while it misses frames: float32 gives way to compact frames (for good:
// precision is not raised again), compact frames double N, and N is halved again after a quiet
// spell (FrameChoice is the start).
struct FrameChoice {
  bool compact = false;
  int divider = 1;
  bool auto_rate = false;
};
// The topics for a drawing mode and frame choice; with compact frames the particle topic is
// net::compact_topic(speeds, divider) and the mesh the compact mesh (net::kTopicCompactMesh)
// unless `compact_mesh` is false (a server that publishes none).
std::set<std::string> viewer_topics(DrawMode mode, bool colour_by_speed, const FrameChoice& choice,
                                    bool compact_mesh = true);

// What the link delivers, for the HUD.
struct LinkStats {
  double bytes_per_second = 0;      // every topic, over the last whole second
  std::uint64_t frames_missed = 0;  // particle frames of the subscribed rate that never came
  std::uint64_t frames_received = 0;
  bool compact = false;  // the particle topic now subscribed is compact
  int divider = 1;       // and its rate divider
  std::string note;      // e.g. why compact frames are off; empty when nothing to say
};

struct SessionSettings {
  using Millis = std::chrono::milliseconds;
  std::string pub_endpoint;
  std::string cmd_endpoint;
  Millis command_timeout{1000};
  // Without any message for this long, ask the server for its state (a paused server publishes
  // little); a viewer that hears nothing, not even a reply, for `silence_limit` is disconnected.
  Millis heartbeat{700};
  Millis silence_limit{2500};
  net::ClientSecurity security;  // CURVE keys (--curve-key/--server-key), or none
  FrameChoice frames;            // float32 unless asked
  // auto_rate: a window with more than this share of frames missed doubles the divider; a rate
  // is raised again after `raise_after` without a miss.
  Millis rate_window{2000};
  double miss_share = 0.15;
  Millis raise_after{10000};
};

class ViewerSession {
 public:
  using Clock = std::chrono::steady_clock;

  explicit ViewerSession(SessionSettings settings);
  ~ViewerSession();
  ViewerSession(const ViewerSession&) = delete;
  ViewerSession& operator=(const ViewerSession&) = delete;

  // Takes in what arrived on both sockets and sends a heartbeat when due.
  void update(Clock::time_point now = Clock::now());

  // The drawing mode decides the topics (viewer_topics). set_mesh_visible(v) is the mesh mode or
  // the particles mode.
  void set_draw_mode(DrawMode mode);
  DrawMode draw_mode() const { return draw_mode_; }
  void set_mesh_visible(bool visible);
  bool mesh_visible() const { return draw_mode_ == DrawMode::mesh; }
  void set_colour_by_speed(bool on);
  bool colour_by_speed() const { return colour_by_speed_; }
  const std::set<std::string>& topics() const { return subscriber_.topics(); }

  // Steering (ignored while the server says we may only watch).
  SliderModel& sliders() { return sliders_; }
  const SliderModel& sliders() const { return sliders_; }
  // Commits slider i; sends one set command when its value changed.
  void commit_slider(std::size_t i);
  void restart();
  void toggle_pause();
  // False while the server says this client may only watch (or before it said anything).
  bool may_steer() const { return !sliders_.read_only(); }

  // The solid bodies: shapes from the latest State, poses from the latest particle frame. The
  // generation grows whenever the shapes change (a body added or removed, a new scene).
  const std::vector<BodyModel>& bodies() const { return bodies_; }
  std::uint64_t body_shapes_generation() const { return body_shapes_generation_; }
  // A dragged body's new pose and velocity, box frame (ignored while we may only watch). One
  // move is in flight at a time: a newer target replaces one still waiting, so a slow link
  // carries no backlog, and the last target of a drag is always sent.
  void move_body(std::uint32_t id, const Eigen::Vector3f& position,
                 const Eigen::Vector3f& velocity);

  ConnectionState connection(Clock::time_point now = Clock::now()) const;
  // Latest frames; nullptr until one arrived. The generation counters grow with each new frame,
  // so the renderer uploads a frame exactly once.
  const sph::v1::ParticleFrame* particles() const { return particles_ ? &*particles_ : nullptr; }
  std::uint64_t particle_generation() const { return particle_generation_; }
  const sph::v1::MeshFrame* mesh() const { return mesh_ ? &*mesh_ : nullptr; }
  std::uint64_t mesh_generation() const { return mesh_generation_; }
  // The last refusal or failure of a restart or pause command, for the panel; empty when the last
  // one succeeded (a refused set is kept by its slider, Slider::error).
  const std::string& last_command_error() const { return last_command_error_; }
  std::uint64_t dropped_messages() const { return subscriber_.dropped(); }
  const std::string& last_drop_reason() const { return subscriber_.last_drop_reason(); }
  const LinkStats& link() const { return link_; }
  const FrameChoice& frame_choice() const { return choice_; }
  void set_frame_choice(const FrameChoice& choice);
  const SessionSettings& settings() const { return settings_; }

 private:
  void take_published(Clock::time_point now);
  void take_replies(Clock::time_point now);
  void ask_state();
  void take_state(const sph::v1::State& state, bool from_reply);
  void resubscribe();
  void count_link(const net::Published& msg, Clock::time_point now);
  void adapt_rate(Clock::time_point now);
  std::string subscribed_particle_topic() const;
  bool compact_subscribed() const { return choice_.compact && !server_lacks_compact_; }

  SessionSettings settings_;
  // Declared first so it is destroyed last, after every socket.
  zmq::context_t context_;
  net::Subscriber subscriber_;
  std::unique_ptr<CommandWorker> commands_;
  SliderModel sliders_;

  // Speeds come only when they will be drawn.
  bool speeds_subscribed() const { return colour_by_speed_ && draw_mode_ != DrawMode::surface; }

  DrawMode draw_mode_ = DrawMode::particles;
  bool colour_by_speed_ = false;
  std::optional<sph::v1::ParticleFrame> particles_;
  std::uint64_t particle_generation_ = 0;
  std::vector<BodyModel> bodies_;
  std::uint64_t body_shapes_generation_ = 0;
  std::uint64_t body_shapes_revision_ = 0;  // of the State the shapes came from
  std::optional<sph::v1::Command> waiting_move_;
  void send_waiting_move();
  std::optional<sph::v1::MeshFrame> mesh_;
  std::uint64_t mesh_generation_ = 0;
  std::string last_command_error_;

  FrameChoice choice_;
  bool server_lacks_compact_ = false;       // its State says it publishes no compact frames we read
  bool server_lacks_compact_mesh_ = false;  // nor compact meshes we read
  LinkStats link_;
  std::optional<std::uint64_t> last_sequence_;
  Clock::time_point bytes_window_start_{};
  std::uint64_t bytes_in_window_ = 0;
  Clock::time_point rate_window_start_{};
  std::uint64_t window_received_ = 0, window_missed_ = 0;
  Clock::time_point last_miss_{};

  std::optional<Clock::time_point> last_heard_;
  Clock::time_point last_asked_{};
  // The next state taken is the first from a (possibly new) server: take it whatever its revision.
  bool fresh_connection_ = true;
};

}  // namespace sph::viewer
