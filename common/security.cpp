#include "security.h"

#include <cctype>
#include <sstream>

namespace sph::net {
namespace {

// "tcp://HOST:PORT" -> HOST (brackets removed from an IPv6 literal); nullopt for non-tcp.
std::optional<std::string> tcp_host(std::string_view endpoint) {
  constexpr std::string_view kTcp = "tcp://";
  if (!endpoint.starts_with(kTcp)) return std::nullopt;
  std::string_view rest = endpoint.substr(kTcp.size());
  // A connect-side source ("tcp://src;dst:port") names the remote side after ';'.
  if (const auto semi = rest.find(';'); semi != std::string_view::npos)
    rest = rest.substr(semi + 1);
  if (rest.starts_with("[")) {
    const auto close = rest.find(']');
    if (close == std::string_view::npos) return std::string(rest);
    return std::string(rest.substr(1, close - 1));
  }
  const auto colon = rest.rfind(':');
  return std::string(rest.substr(0, colon));
}

bool is_loopback_ipv4(const std::string& host) {
  // 127.0.0.0/8: four dot-separated numbers, the first 127.
  if (!host.starts_with("127.")) return false;
  int dots = 0;
  for (char c : host) {
    if (c == '.')
      ++dots;
    else if (!std::isdigit(static_cast<unsigned char>(c)))
      return false;
  }
  return dots == 3;
}

std::string plural(std::size_t n, const char* word) {
  return std::to_string(n) + " " + word + (n == 1 ? "" : "s");
}

}  // namespace

bool is_loopback_endpoint(std::string_view endpoint) {
  if (endpoint.starts_with("ipc://") || endpoint.starts_with("inproc://")) return true;
  const auto host = tcp_host(endpoint);
  if (!host) return false;
  std::string lower;
  for (char c : *host) lower += static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return is_loopback_ipv4(lower) || lower == "::1" || lower == "localhost" || lower == "lo";
}

std::optional<std::string> check_server_security(const ServerSecurityOptions& options,
                                                 const std::vector<std::string>& endpoints) {
  const bool lists = !options.allow_steer.empty() || !options.allow_watch.empty();
  if (options.insecure_open && (options.curve() || lists))
    return "--insecure-open contradicts --curve-secret/--allow-steer/--allow-watch: choose "
           "either an authenticated server (keys) or an open one";
  if (lists && !options.curve())
    return "--allow-steer/--allow-watch need --curve-secret FILE, the server's secret key "
           "(make one with `sphctl keygen server`)";
  if (options.curve() && !lists)
    return "--curve-secret needs --allow-steer and/or --allow-watch: without an allow-list, "
           "CURVE admits any client key. Collect the clients' `.key` files in a folder and pass "
           "--allow-steer FOLDER";
  if (options.curve() || options.insecure_open) return std::nullopt;
  for (const auto& endpoint : endpoints) {
    if (is_loopback_endpoint(endpoint)) continue;
    std::ostringstream message;
    message << "refusing to serve " << endpoint
            << " without keys: anyone who can reach this machine could steer the simulation "
               "and read every frame.\n"
               "To serve other machines with CURVE authentication and encryption:\n"
               "  sphctl keygen server                 # here: writes server.key, "
               "server.key_secret\n"
               "  sphctl keygen laptop                 # on each client machine\n"
               "  mkdir steer && cp laptop.key steer/  # copy each client's public .key here\n"
               "  sph-server --allow-remote --pub tcp://0.0.0.0:5570 --cmd tcp://0.0.0.0:5571 \\\n"
               "      --curve-secret server.key_secret --allow-steer steer/\n"
               "      [--allow-watch watch/]           # keys that may only watch\n"
               "and give server.key to the clients (sph-viewer/sphctl --curve-key "
               "laptop.key_secret --server-key server.key).\n"
               "Or pass --insecure-open to serve without authentication on a network you trust.";
    return message.str();
  }
  return std::nullopt;
}

ServerSecurity::ServerSecurity(zmq::context_t& context, const ServerSecurityOptions& options,
                               ZapHandler::Log log) {
  if (!options.curve()) return;
  keys_ = read_secret_certificate(options.secret_key_file);
  if (!options.allow_steer.empty()) policy_.steer = read_allow_list(options.allow_steer);
  if (!options.allow_watch.empty()) policy_.watch = read_allow_list(options.allow_watch);
  // A key on both lists steers; drop it from the watch list so describe() counts it once.
  for (const auto& key : policy_.steer) policy_.watch.erase(key);
  zap_ = std::make_unique<ZapHandler>(context, policy_, std::move(log));
}

void ServerSecurity::configure(zmq::socket_t& socket, std::string_view domain) const {
  if (!curve()) return;
  socket.set(zmq::sockopt::curve_server, true);
  socket.set(zmq::sockopt::curve_secretkey, keys_.secret_key);
  socket.set(zmq::sockopt::zap_domain, domain);
}

void ServerSecurity::configure_command_socket(zmq::socket_t& socket) const {
  configure(socket, kZapDomainCommands);
}

void ServerSecurity::configure_publish_socket(zmq::socket_t& socket) const {
  configure(socket, kZapDomainPublish);
}

Role ServerSecurity::role_of(const zmq::message_t& frame) const {
  if (!curve()) return Role::steer;
  const char* user = zmq_msg_gets(frame.handle(), "User-Id");
  if (user == nullptr) return Role::none;
  if (user == kUserIdSteer) return Role::steer;
  if (user == kUserIdWatch) return Role::watch;
  return Role::none;
}

std::string ServerSecurity::describe() const {
  if (!curve()) return "open (no authentication: every client may steer)";
  return "CURVE, server key " + keys_.public_key + ", " +
         plural(policy_.steer.size(), "steering key") + ", " +
         plural(policy_.watch.size(), "watch-only key");
}

ClientSecurity::ClientSecurity(const ClientSecurityOptions& options) {
  const bool have_key = !options.key_file.empty(), have_server = !options.server_key_file.empty();
  if (have_key != have_server)
    throw KeyError(have_key ? "--curve-key needs --server-key FILE (the server's public .key)"
                            : "--server-key needs --curve-key FILE (this client's .key_secret, "
                              "made with `sphctl keygen NAME`)");
  if (!have_key) return;
  client_ = read_secret_certificate(options.key_file);
  server_public_key_ = read_certificate(options.server_key_file).public_key;
}

ClientSecurity::ClientSecurity(KeyPair client, std::string server_public_key)
    : client_(std::move(client)), server_public_key_(std::move(server_public_key)) {
  if (auto problem = z85_key_problem(server_public_key_); !problem.empty())
    throw KeyError("server public key: " + problem);
  if (public_key_of(client_.secret_key) != client_.public_key)
    throw KeyError("client key pair: the public key does not belong to the secret key");
}

void ClientSecurity::configure(zmq::socket_t& socket) const {
  if (!curve()) return;
  socket.set(zmq::sockopt::curve_serverkey, server_public_key_);
  socket.set(zmq::sockopt::curve_publickey, client_.public_key);
  socket.set(zmq::sockopt::curve_secretkey, client_.secret_key);
}

}  // namespace sph::net
