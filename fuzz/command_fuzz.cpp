// Fuzz target: the bytes a client sends on the command socket, through the server's decoding and
// command handling, the way the server's two threads do it (server/net_loop.cpp parses the
// Command, server/sim_loop.cpp applies it with server::handle_command, then steps).
//
// Invariants checked on every input, beyond "no crash, no sanitizer report":
// - a reply names its request, and ok == (code == OK); a refusal says why;
// - the reply serialises and parses back (a client must be able to read every reply);
// - a refused command changes nothing (commands are all or nothing);
// - the particle count never exceeds the server's limit, and after a step every particle
//   position and velocity is finite (nothing non-finite may be published).
#include <cmath>
#include <string>

#include "command_handler.h"
#include "fuzz_target.h"
#include "sph/scene.h"
#include "topics.h"

namespace {

using sph::fuzz::require;

// Small enough that an input costs a few milliseconds, big enough for a real neighbour grid.
constexpr double kParticles = 600;
constexpr std::size_t kMaxParticles = 2000;

sph::SceneDesc fuzz_scene() {
  sph::SceneDesc scene = sph::default_scene();
  scene.params.particle_count = kParticles;
  return scene;
}

void check_reply(const sph::v1::Command& command, const sph::server::CommandOutcome& outcome) {
  const sph::v1::Reply& reply = outcome.reply;
  require(reply.request_id() == command.request_id(), "reply names another request");
  require(reply.ok() == (reply.code() == sph::v1::OK), "ok disagrees with the error code");
  if (!reply.ok()) require(!reply.error().empty(), "a refusal without a reason");
  require(outcome.deferred || reply.has_state(), "an immediate reply without a state");
  std::string bytes;
  require(reply.SerializeToString(&bytes), "reply does not serialise");
  sph::v1::Reply back;
  require(back.ParseFromString(bytes), "reply does not parse back (invalid UTF-8 in a string?)");
  for (const auto& p : reply.state().parameters())
    require(std::isfinite(p.value()) && std::isfinite(p.pending_value()),
            "non-finite parameter in the state");
}

void check_particles(const sph::Simulation& sim) {
  const sph::Particles& particles = sim.particles();
  require(particles.size() <= kMaxParticles, "particle count beyond the server's limit");
  for (std::size_t i = 0; i < particles.size(); ++i)
    require(particles.position[i].allFinite() && particles.velocity[i].allFinite(),
            "non-finite particle after a step");
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  sph::v1::Command command;
  // The network thread answers MALFORMED to bytes that do not parse; nothing else happens.
  if (!command.ParseFromArray(data, static_cast<int>(size))) return 0;

  sph::server::SimState state(fuzz_scene(), kMaxParticles, sph::server::ServerParameters{});
  // Half the inputs run against a paused server, so "step N" is accepted too.
  state.paused = size % 2 == 0;
  const std::string before = sph::server::make_state(state).SerializeAsString();
  const auto outcome = sph::server::handle_command(command, state);
  check_reply(command, outcome);
  if (!outcome.reply.ok())
    require(sph::server::make_state(state).SerializeAsString() == before,
            "a refused command changed the state");

  // What the simulation thread does next: a step when running or stepping (one is enough to run
  // every stage with the new values).
  if (!state.paused || state.steps_remaining > 0) state.sim.step();
  check_particles(state.sim);
  return 0;
}
