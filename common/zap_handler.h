// The ZAP handler (ZeroMQ RFC 27) that decides which CURVE clients the server admits and with
// which role. Without a ZAP handler, a CURVE server accepts any client key: encryption without
// authentication. With it, libzmq asks the handler about every new connection; the handler's
// "user id" then travels on every message from that connection as the "User-Id" property
// (zmq_msg_gets), which is how the server tells a steering client from a watch-only one.
#pragma once

#include <atomic>
#include <cstdint>
#include <functional>
#include <set>
#include <string>
#include <string_view>
#include <thread>
#include <zmq.hpp>

namespace sph::net {

// What a client may do. Steering implies watching.
enum class Role { none, watch, steer };
std::string_view to_string(Role role);

// ZAP domains the server puts on its sockets (ZMQ_ZAP_DOMAIN), so one handler can tell the command
// socket from the publish socket.
inline constexpr std::string_view kZapDomainCommands = "sph-commands";
inline constexpr std::string_view kZapDomainPublish = "sph-publish";

// ZAP user ids, read back from received messages as the "User-Id" property.
inline constexpr std::string_view kUserIdSteer = "steer";
inline constexpr std::string_view kUserIdWatch = "watch";

// The allow-lists: Z85 public keys.
struct AccessPolicy {
  std::set<std::string> steer;  // may send any command, and watch
  std::set<std::string> watch;  // may subscribe and ask for the state only
  Role role_of(const std::string& z85_public_key) const;
};

// The handler's answer to one ZAP request (RFC 27 status codes: 200 accept, 400 refuse,
// 500 internal error / malformed request).
struct ZapDecision {
  int status = 400;
  std::string status_text;
  std::string user_id;  // empty unless accepted
};

// The decision alone, without sockets, for tests. `credentials` are the raw ZAP credential frames
// (for CURVE: one frame, the client's 32-byte public key).
ZapDecision decide(const AccessPolicy& policy, std::string_view domain, std::string_view mechanism,
                   std::string_view credentials);

// Owns the socket bound to inproc://zeromq.zap.01 on `context`, served by its own thread (the only
// one that touches the socket). Construct it before binding any CURVE server socket on the same
// context and destroy it before the context is closed: zmq_ctx_term waits for this socket.
class ZapHandler {
 public:
  // Called from the handler thread for every refusal (and every admission), with a line a log can
  // print. Keep it cheap and thread-safe (writing to stderr is fine).
  using Log = std::function<void(const std::string& line)>;

  // Throws zmq::error_t when the ZAP endpoint cannot be bound (another handler owns it already).
  ZapHandler(zmq::context_t& context, AccessPolicy policy, Log log = {});
  ~ZapHandler();
  ZapHandler(const ZapHandler&) = delete;
  ZapHandler& operator=(const ZapHandler&) = delete;

  std::uint64_t admitted() const { return admitted_.load(); }
  std::uint64_t refused() const { return refused_.load(); }

 private:
  void serve(zmq::socket_t& socket);
  void answer(zmq::socket_t& socket);

  const AccessPolicy policy_;
  const Log log_;
  std::atomic<bool> stop_{false};
  std::atomic<std::uint64_t> admitted_{0};
  std::atomic<std::uint64_t> refused_{0};
  std::thread thread_;
};

}  // namespace sph::net
