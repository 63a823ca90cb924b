// Who may reach the server, and how sockets are secured: the server's CURVE setup (its key pair,
// the allow-lists, the ZAP handler), the client's CURVE setup, and the rule that a server reachable
// from other machines must not run without keys unless the user says so explicitly.
//
// Server side, in order: check_server_security(options, endpoints) before anything else (it names
// the problem and how to fix it), then a ServerSecurity on the server's context, then
// configure_*_socket on each socket before bind, then role_of(frame) for each received command.
#pragma once

#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>
#include <zmq.hpp>

#include "curve_keys.h"
#include "zap_handler.h"

namespace sph::net {

// Server command-line choices (see security_cli.h for the flags).
struct ServerSecurityOptions {
  std::string secret_key_file;  // --curve-secret: the server's secret certificate
  std::string allow_steer;      // --allow-steer: file or folder of client keys that may steer
  std::string allow_watch;      // --allow-watch: file or folder of client keys that may only watch
  bool insecure_open = false;   // --insecure-open: serve other machines without authentication
  bool curve() const { return !secret_key_file.empty(); }
};

// True for endpoints only this machine can reach: ipc://, inproc://, and tcp:// on 127.0.0.0/8,
// ::1, localhost or the interface "lo". Anything else (tcp://*, 0.0.0.0, a LAN address, a host
// name, other transports) counts as remote: when in doubt, ask for keys.
bool is_loopback_endpoint(std::string_view endpoint);

// nullopt when the options are consistent and safe for `endpoints`; otherwise the message to print
// (it names the endpoint and spells out the `sphctl keygen` steps or the conflicting flags).
std::optional<std::string> check_server_security(const ServerSecurityOptions& options,
                                                 const std::vector<std::string>& endpoints);

// The server's security for one ZeroMQ context. Open (no CURVE): every client steers. With CURVE:
// loads the keys (throws KeyError with the file and the problem) and runs the ZAP handler.
// Declare it after the context and before the sockets, so it outlives the sockets and dies before
// the context.
class ServerSecurity {
 public:
  ServerSecurity(zmq::context_t& context, const ServerSecurityOptions& options,
                 ZapHandler::Log log = {});

  bool curve() const { return zap_ != nullptr; }
  const std::string& public_key() const { return keys_.public_key; }

  // Set CURVE server options and the ZAP domain; call before bind. No-ops when open.
  void configure_command_socket(zmq::socket_t& socket) const;
  void configure_publish_socket(zmq::socket_t& socket) const;

  // The role of the client that sent `frame` (a frame it sent, e.g. the command body, not the
  // routing id a ROUTER prepends). Open server: steer. CURVE: from the ZAP user id; a message
  // without one (it cannot happen with the handler running) gets none: refuse rather than guess.
  Role role_of(const zmq::message_t& frame) const;
  bool may_steer(const zmq::message_t& frame) const { return role_of(frame) == Role::steer; }

  // One line for the server's start-up log, e.g. "CURVE, 2 steering keys, 1 watch-only key".
  std::string describe() const;

  const ZapHandler* zap() const { return zap_.get(); }

 private:
  void configure(zmq::socket_t& socket, std::string_view domain) const;

  KeyPair keys_;
  AccessPolicy policy_;
  std::unique_ptr<ZapHandler> zap_;
};

// Client command-line choices.
struct ClientSecurityOptions {
  std::string key_file;         // --curve-key: this client's secret certificate
  std::string server_key_file;  // --server-key: the server's public certificate
};

// A client's CURVE keys, or none (plain connection). A small value: clients that rebuild their
// sockets keep a copy and configure every new socket with it.
class ClientSecurity {
 public:
  ClientSecurity() = default;  // open
  // Both files or neither; throws KeyError naming the file and the problem.
  explicit ClientSecurity(const ClientSecurityOptions& options);
  ClientSecurity(KeyPair client, std::string server_public_key);

  bool curve() const { return !server_public_key_.empty(); }
  // Sets the CURVE client options; call before connect. No-op when open.
  void configure(zmq::socket_t& socket) const;

 private:
  KeyPair client_;
  std::string server_public_key_;
};

}  // namespace sph::net
