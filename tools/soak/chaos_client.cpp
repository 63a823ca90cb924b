#include "chaos_client.h"

#include <array>
#include <cmath>
#include <limits>
#include <thread>

#include "codec.h"
#include "topics.h"

namespace sph::soak {
namespace {

using Clock = std::chrono::steady_clock;
using Millis = std::chrono::milliseconds;

// Live parameters that do not change what a step costs (no mesh subscriber, walls only): valid
// commands must not move the step rate the soak test measures.
struct LiveValue {
  const char* name;
  double lo, hi;
};
constexpr std::array<LiveValue, 3> kLiveValues{
    {{"restitution", 0.2, 0.4}, {"mesh_rate", 5, 30}, {"mesh_spacing", 0.4, 0.8}}};

// Bytes that cannot parse as a Command: an unterminated varint tag, and a length-delimited field
// (set, tag 10) announcing 16 bytes of which only 2 follow.
const std::array<std::string, 2> kMalformed{std::string("\xff\xff\xff\xff", 4),
                                            std::string("\x52\x10\x0a\x0e", 4)};

void sleep_unless_stopped(Millis how_long, const std::atomic<bool>& stop) {
  const auto until = Clock::now() + how_long;
  while (!stop && Clock::now() < until) std::this_thread::sleep_for(Millis(20));
}

}  // namespace

void Tally::merge(const Tally& o) {
  sessions += o.sessions;
  frames += o.frames;
  stalls += o.stalls;
  abandoned += o.abandoned;
  valid_sent += o.valid_sent;
  valid_applied += o.valid_applied;
  invalid_sent += o.invalid_sent;
  invalid_refused += o.invalid_refused;
  wrong_outcomes += o.wrong_outcomes;
  unanswered += o.unanswered;
  for (const auto& p : o.problems) problem(p);
}

void Tally::problem(std::string what) {
  if (problems.size() < 10) problems.push_back(std::move(what));
}

ChaosClient::ChaosClient(zmq::context_t& context, ClientSettings settings)
    : context_(context), settings_(std::move(settings)), random_(settings_.seed) {}

void ChaosClient::run(const std::atomic<bool>& stop) {
  while (!stop) {
    session(stop);
    sleep_unless_stopped(Millis(roll(500)), stop);  // gone for a while, then back
  }
}

void ChaosClient::session(const std::atomic<bool>& stop) {
  ++tally_.sessions;
  net::Subscriber sub(context_, settings_.pub, 4, settings_.security);
  sub.subscribe(roll(2) ? net::kTopicParticles : net::kTopicParticlesSpeed);
  if (roll(2)) sub.subscribe(net::kTopicState);
  net::CommandClient client(context_, settings_.cmd, settings_.timeout, settings_.security);
  zmq::socket_t raw = raw_socket();

  const auto end = Clock::now() + Millis(1000 + roll(3000));
  while (!stop && Clock::now() < end) {
    const int action = roll(100);
    if (action < 40) {
      read_frames(sub, Millis(100 + roll(200)));
    } else if (action < 55) {
      // Stop reading: the subscriber's queue fills and the server must drop frames for it.
      ++tally_.stalls;
      sleep_unless_stopped(Millis(500 + roll(1500)), stop);
    } else if (action < 75) {
      valid_command(client);
    } else if (action < 95) {
      invalid_command(client, raw);
    } else {
      abandon_request();
    }
  }
}

void ChaosClient::read_frames(net::Subscriber& sub, Millis how_long) {
  const auto until = Clock::now() + how_long;
  while (Clock::now() < until)
    if (auto msg = sub.poll(Millis(20)); msg && msg->particles()) ++tally_.frames;
}

void ChaosClient::valid_command(net::CommandClient& client) {
  if (!settings_.may_steer) {
    // A watcher may ask for the state; its attempts to steer are refused.
    if (roll(2)) {
      ++tally_.valid_sent;
      const auto r = client.get_state();
      if (r.status == net::CommandStatus::no_server)
        ++tally_.unanswered;
      else if (r.ok() && !r.state.may_steer())
        ++tally_.valid_applied;
      else
        tally_.problem("watcher get_state: " + r.error + " may_steer " +
                       std::to_string(r.state.may_steer()));
      if (!r.ok() && r.status != net::CommandStatus::no_server) ++tally_.wrong_outcomes;
      return;
    }
    ++tally_.invalid_sent;
    expect_refusal(client.set({{"restitution", 0.3}}), {v1::NOT_ALLOWED}, "watcher set");
    return;
  }
  ++tally_.valid_sent;
  net::CommandResult r;
  std::string name;
  double value = 0;
  if (roll(4) == 0) {
    r = client.get_state();
  } else {
    const LiveValue& live = kLiveValues[roll(kLiveValues.size())];
    name = live.name;
    value = uniform(live.lo, live.hi);
    r = client.set({{name, value}});
  }
  if (r.status == net::CommandStatus::no_server) {
    ++tally_.unanswered;
    return;
  }
  // Applied: ok, and the state in the reply (taken right after the command, before any other
  // client's) holds the value.
  const auto* p = name.empty() ? nullptr : net::find_parameter(r.state, name);
  if (r.ok() && (name.empty() || (p && p->value() == value))) {
    ++tally_.valid_applied;
    return;
  }
  ++tally_.wrong_outcomes;
  tally_.problem("valid " + (name.empty() ? std::string("get_state") : "set " + name) +
                 " not applied: " + r.error);
}

void ChaosClient::invalid_command(net::CommandClient& client, zmq::socket_t& raw) {
  ++tally_.invalid_sent;
  const int kind = roll(9);
  // A watcher is refused before its command is looked at (except bytes that do not parse).
  auto codes = [&](std::set<v1::ErrorCode> expected) {
    return settings_.may_steer ? expected : std::set<v1::ErrorCode>{v1::NOT_ALLOWED};
  };
  switch (kind) {
    case 0:
      return expect_refusal(client.set({{"no_such_parameter", 1}}), codes({v1::BAD_PARAMETER}),
                            "unknown parameter");
    case 1:
      return expect_refusal(client.set({{"restitution", 5}}), codes({v1::BAD_PARAMETER}),
                            "out of range");
    case 2:
      return expect_refusal(client.set({{"gravity", std::numeric_limits<double>::quiet_NaN()}}),
                            codes({v1::BAD_PARAMETER}), "NaN");
    case 3:
      return expect_refusal(client.set({{"particle_count", 2e6}}),
                            codes({v1::BAD_PARAMETER, v1::RESOURCE_LIMIT}), "too many particles");
    case 4:
      return expect_refusal(client.step(1), codes({v1::BAD_STATE}), "step while running");
    case 5:
      return expect_refusal(client.send(v1::Command{}), codes({v1::UNKNOWN_COMMAND}),
                            "empty command");
    case 6:
      return expect_refusal(client.load_scene_json("{\"blocks\": [{\"min\": [0]}]}"),
                            codes({v1::BAD_SCENE}), "bad scene");
    default:
      break;
  }
  v1::Reply reply;
  std::set<v1::ErrorCode> expected;
  bool answered = false;
  if (kind == 7) {
    answered = raw_request(raw, kMalformed[roll(kMalformed.size())], reply);
    expected = {v1::MALFORMED};
  } else {
    v1::Command wrong_version;
    wrong_version.set_protocol_version(net::kProtocolVersion + 100);
    wrong_version.set_request_id(1 + random_() % 1000000);
    wrong_version.mutable_get_state();
    answered = raw_request(raw, wrong_version.SerializeAsString(), reply);
    expected = {v1::VERSION_MISMATCH};
  }
  if (!answered) {
    ++tally_.unanswered;
  } else if (!reply.ok() && expected.count(reply.code())) {
    ++tally_.invalid_refused;
  } else {
    ++tally_.wrong_outcomes;
    tally_.problem(std::string(kind == 7 ? "malformed" : "wrong version") + ": got " +
                   v1::ErrorCode_Name(reply.code()));
  }
}

void ChaosClient::expect_refusal(const net::CommandResult& r, std::set<v1::ErrorCode> codes,
                                 const std::string& what) {
  if (r.status == net::CommandStatus::no_server) {
    ++tally_.unanswered;
  } else if (r.status == net::CommandStatus::server_error && codes.count(r.code)) {
    ++tally_.invalid_refused;
  } else {
    ++tally_.wrong_outcomes;
    tally_.problem(what + ": expected a refusal, got " +
                   (r.ok() ? std::string("ok") : v1::ErrorCode_Name(r.code) + " " + r.error));
  }
}

zmq::socket_t ChaosClient::raw_socket() {
  zmq::socket_t raw(context_, zmq::socket_type::dealer);
  raw.set(zmq::sockopt::linger, 0);
  settings_.security.configure(raw);
  raw.connect(settings_.cmd);
  return raw;
}

bool ChaosClient::raw_request(zmq::socket_t& raw, const std::string& bytes, v1::Reply& reply) {
  if (!raw.send(zmq::buffer(bytes), zmq::send_flags::dontwait)) return false;
  const auto deadline = Clock::now() + settings_.timeout;
  std::vector<zmq::pollitem_t> items{{raw.handle(), 0, ZMQ_POLLIN, 0}};
  while (Clock::now() < deadline) {
    if (zmq::poll(items, Millis(50)) == 0) continue;
    zmq::message_t msg;
    if (!raw.recv(msg, zmq::recv_flags::dontwait)) continue;
    // One request in flight per socket: the first reply that parses is ours (a late reply to an
    // earlier, timed-out request would be too, which only makes the tally stricter).
    if (reply.ParseFromArray(msg.data(), static_cast<int>(msg.size()))) return true;
  }
  return false;
}

void ChaosClient::abandon_request() {
  // A request whose sender is gone when the reply comes: the server must drop the reply.
  ++tally_.abandoned;
  zmq::socket_t raw(context_, zmq::socket_type::dealer);
  raw.set(zmq::sockopt::linger, 200);  // long enough for the request itself to leave
  settings_.security.configure(raw);
  raw.connect(settings_.cmd);
  v1::Command command;
  command.set_protocol_version(net::kProtocolVersion);
  command.mutable_get_state();
  raw.send(zmq::buffer(command.SerializeAsString()), zmq::send_flags::dontwait);
}

}  // namespace sph::soak
