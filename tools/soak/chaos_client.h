// One misbehaving client of the soak test. It loops through sessions until told to stop: connect
// (subscriber, command client and a raw DEALER), then a random mix of reading frames, not reading
// at all for a while (its queue fills and the server must drop for it, not wait), valid commands
// (whose effect it checks in the reply), invalid commands (which must be refused with the right
// code), requests it abandons before the reply, then disconnect and come back.
#pragma once

#include <atomic>
#include <chrono>
#include <cstdint>
#include <random>
#include <set>
#include <string>
#include <vector>
#include <zmq.hpp>

#include "client.h"
#include "security.h"

namespace sph::soak {

// What a client saw. Merged over all clients for the report.
struct Tally {
  std::uint64_t sessions = 0;         // connect ... disconnect cycles
  std::uint64_t frames = 0;           // particle frames received
  std::uint64_t stalls = 0;           // periods of not reading
  std::uint64_t abandoned = 0;        // requests sent and left before the reply
  std::uint64_t valid_sent = 0;       // commands that must be applied
  std::uint64_t valid_applied = 0;    // ... and were, with the value checked in the reply
  std::uint64_t invalid_sent = 0;     // commands that must be refused
  std::uint64_t invalid_refused = 0;  // ... and were, with an expected error code
  std::uint64_t wrong_outcomes = 0;   // valid refused, invalid applied, or a wrong code
  std::uint64_t unanswered = 0;       // no reply within the timeout
  std::vector<std::string> problems;  // the first few wrong outcomes, described

  void merge(const Tally& other);
  void problem(std::string what);
};

struct ClientSettings {
  std::string pub, cmd;
  net::ClientSecurity security;  // CURVE keys, or none
  bool may_steer = true;         // false: a watch-only key, every steering command is NOT_ALLOWED
  std::chrono::milliseconds timeout{5000};
  std::uint32_t seed = 1;
};

class ChaosClient {
 public:
  ChaosClient(zmq::context_t& context, ClientSettings settings);
  void run(const std::atomic<bool>& stop);  // until `stop` is set
  const Tally& tally() const { return tally_; }

 private:
  void session(const std::atomic<bool>& stop);
  void read_frames(net::Subscriber& sub, std::chrono::milliseconds how_long);
  void valid_command(net::CommandClient& client);
  void invalid_command(net::CommandClient& client, zmq::socket_t& raw);
  void abandon_request();
  void expect_refusal(const net::CommandResult& result, std::set<v1::ErrorCode> codes,
                      const std::string& what);
  bool raw_request(zmq::socket_t& raw, const std::string& bytes, v1::Reply& reply);
  zmq::socket_t raw_socket();
  int roll(int n) { return std::uniform_int_distribution<int>(0, n - 1)(random_); }
  double uniform(double lo, double hi) {
    return std::uniform_real_distribution<double>(lo, hi)(random_);
  }

  zmq::context_t& context_;
  ClientSettings settings_;
  std::mt19937 random_;
  Tally tally_;
};

}  // namespace sph::soak
