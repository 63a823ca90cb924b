// sph-replay as a library: serves a recording (docs/recording.md) on the same topics and command
// protocol as sph-server, so sph-viewer, sphctl and the Python client work against it unchanged.
//
// Playback follows the recorded wall-clock stamps scaled by the speed. Every State it publishes is
// the recorded one with the replay's own revision counter (growing with every message it sends,
// so a client's "keep the highest revision" rule survives seeking backwards), the replay's paused
// flag, and " (replay)" after the scene name; every particle frame carries that revision too.
// Commands: get_state, pause, resume, step N (N particle frames), seek T and speed X; set,
// restart and load_scene are refused with NOT_LIVE. Paused, the current frame is sent again ten
// times a second so that a viewer joining then sees it. tests/recording/replay_test.cpp.
#pragma once

#include <atomic>
#include <chrono>
#include <cstdint>
#include <memory>
#include <set>
#include <string>
#include <vector>
#include <zmq.hpp>

#include "recording.h"
#include "security.h"
#include "sph.pb.h"
#include "topics.h"

namespace sph::replay {

struct ReplayOptions {
  std::string pub_endpoint{net::kDefaultPubEndpoint};
  std::string cmd_endpoint{net::kDefaultCmdEndpoint};
  bool loop = false;         // start again at the end instead of pausing there
  double speed = 1.0;        // playback speed against the recorded wall clock
  bool start_paused = false; // paused on the first particle frame
  double idle_rate = 10.0;   // Hz: the current frame again while paused
  net::ServerSecurityOptions security;
};

class Replay {
 public:
  // Binds both endpoints (throws std::runtime_error naming the endpoint). `recording` must
  // outlive the replay.
  Replay(const rec::RecordingReader& recording, const ReplayOptions& options);
  ~Replay();

  const std::string& pub_endpoint() const { return pub_endpoint_; }
  const std::string& cmd_endpoint() const { return cmd_endpoint_; }
  std::size_t particle_frames() const { return frame_records_.size(); }

  void run(const std::atomic<bool>& stop);

 private:
  using Clock = std::chrono::steady_clock;

  void on_command();
  void on_subscription();
  void emit(std::size_t index);        // publishes record `index` and makes it current
  void publish_frame();                // the current particle frame, to the topics wanted
  void publish_state();                // the current state (new revision)
  v1::State current_state();           // what get_state and replies carry
  bool wanted(std::string_view topic) const;
  void send(std::string_view topic, const std::string& body);
  void rebase();                       // playback clock restarts from the last emitted record
  void seek_to(std::size_t frame_pos);  // emits the state and frame at frame_records_[frame_pos]
  std::optional<std::string> handle(const v1::Command& command, v1::ErrorCode& code);

  const rec::RecordingReader& recording_;
  ReplayOptions options_;
  zmq::context_t context_;
  std::unique_ptr<net::ServerSecurity> security_;
  zmq::socket_t xpub_, router_;
  std::string pub_endpoint_, cmd_endpoint_;
  std::set<std::string> subscriptions_;

  std::vector<std::size_t> frame_records_;  // indices of the particle frame records
  std::size_t pos_ = 0;                     // next record to emit
  bool paused_ = false;
  bool at_end_ = false;
  double speed_ = 1.0;
  std::uint64_t revision_ = 0;
  Clock::time_point base_wall_;
  double base_rec_ = 0;  // recorded wall time that base_wall_ stands for
  double last_emitted_wall_ = 0;
  Clock::time_point next_idle_;

  bool have_state_ = false;
  v1::State state_;
  bool have_frame_ = false;
  v1::ParticleFrame frame_;
  std::string mesh_;  // the latest mesh body, sent again with the frame while paused
};

}  // namespace sph::replay
