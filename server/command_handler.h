// Applies one Command to the simulation thread's state, all or nothing: a command that fails
// leaves everything as it was and says why in the reply.
#pragma once

#include "sim_state.h"
#include "sph.pb.h"

namespace sph::server {

struct CommandOutcome {
  v1::Reply reply;        // complete unless deferred
  bool deferred = false;  // "step N": answered when the last of the N steps is done
  bool changed = false;   // the state changed: publish it on the state topic
  // A body moved: no new revision (the frames carry poses), but a get_state after the reply
  // must see the new pose, so the network thread's snapshot is refreshed.
  bool moved = false;
};

CommandOutcome handle_command(const v1::Command& command, SimState& state);

// Limits on "step N" (a single request should not hold the simulation for hours).
inline constexpr std::uint32_t kMaxStepsPerRequest = 100'000;

}  // namespace sph::server
