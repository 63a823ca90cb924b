#include "zap_handler.h"

#include <array>
#include <future>
#include <vector>
#include <zmq_addon.hpp>

namespace sph::net {
namespace {

// RFC 27: the ZAP endpoint every libzmq context asks, and the only protocol version.
constexpr const char* kZapEndpoint = "inproc://zeromq.zap.01";
constexpr std::string_view kZapVersion = "1.0";
constexpr std::size_t kCurveKeyBytes = 32;

// Z85 text of a raw 32-byte key, or a placeholder for a malformed one (log lines only).
std::string z85_of(std::string_view raw) {
  if (raw.size() != kCurveKeyBytes) {
    std::string placeholder = std::to_string(raw.size());  // (not "<" + ...: GCC 12 -Wrestrict)
    placeholder += "-byte credential";
    return placeholder;
  }
  std::array<char, 41> text{};
  zmq_z85_encode(text.data(), reinterpret_cast<const std::uint8_t*>(raw.data()), raw.size());
  return text.data();
}

}  // namespace

std::string_view to_string(Role role) {
  switch (role) {
    case Role::steer:
      return "steer";
    case Role::watch:
      return "watch";
    case Role::none:
      break;
  }
  return "none";
}

Role AccessPolicy::role_of(const std::string& z85_public_key) const {
  if (steer.count(z85_public_key)) return Role::steer;
  if (watch.count(z85_public_key)) return Role::watch;
  return Role::none;
}

ZapDecision decide(const AccessPolicy& policy, std::string_view domain, std::string_view mechanism,
                   std::string_view credentials) {
  if (domain != kZapDomainCommands && domain != kZapDomainPublish)
    return {400, "unknown ZAP domain '" + std::string(domain) + "'", {}};
  if (mechanism != "CURVE")
    return {400, "only CURVE clients are admitted (got " + std::string(mechanism) + ")", {}};
  if (credentials.size() != kCurveKeyBytes) return {400, "malformed CURVE credentials", {}};
  const Role role = policy.role_of(z85_of(credentials));
  if (role == Role::none) return {400, "client key is in no allow-list", {}};
  // Both roles may watch and may open the command socket (a watcher asks for the state there and
  // gets NOT_ALLOWED for the rest); the user id carries the role to the server.
  const std::string_view user = role == Role::steer ? kUserIdSteer : kUserIdWatch;
  return {200, "OK", std::string(user)};
}

ZapHandler::ZapHandler(zmq::context_t& context, AccessPolicy policy, Log log)
    : policy_(std::move(policy)), log_(std::move(log)) {
  // The socket is created and bound inside the thread that owns it; the constructor waits for the
  // bind so no CURVE socket can accept a connection before the handler is listening (libzmq would
  // then admit it unchecked).
  std::promise<void> bound;
  auto ready = bound.get_future();
  thread_ = std::thread([this, &context, bound = std::move(bound)]() mutable {
    zmq::socket_t socket;
    try {
      socket = zmq::socket_t(context, zmq::socket_type::rep);
      socket.set(zmq::sockopt::linger, 0);
      socket.bind(kZapEndpoint);
    } catch (...) {
      bound.set_exception(std::current_exception());
      return;
    }
    bound.set_value();
    serve(socket);
  });
  try {
    ready.get();
  } catch (...) {
    thread_.join();
    throw;
  }
}

ZapHandler::~ZapHandler() {
  stop_ = true;
  if (thread_.joinable()) thread_.join();
}

void ZapHandler::serve(zmq::socket_t& socket) {
  // Polling with a short timeout lets the destructor stop the thread without a second socket;
  // 50 ms is the longest a shutdown waits.
  std::array<zmq::pollitem_t, 1> items{{{socket.handle(), 0, ZMQ_POLLIN, 0}}};
  while (!stop_) {
    try {
      if (zmq::poll(items.data(), items.size(), std::chrono::milliseconds(50)) > 0) answer(socket);
    } catch (const zmq::error_t& e) {
      if (e.num() == ETERM) return;  // the context is shutting down
      if (log_) log_(std::string("ZAP handler: ") + e.what());
    }
  }
}

void ZapHandler::answer(zmq::socket_t& socket) {
  std::vector<zmq::message_t> request;
  if (!zmq::recv_multipart(socket, std::back_inserter(request))) return;
  // RFC 27 request: version, request id, domain, address, routing id, mechanism, credentials...
  auto frame = [&](std::size_t i) {
    return i < request.size() ? request[i].to_string_view() : std::string_view{};
  };
  ZapDecision decision;
  if (request.size() < 6 || frame(0) != kZapVersion) {
    decision = {500, "malformed ZAP request", {}};
  } else {
    decision = decide(policy_, frame(2), frame(5), frame(6));
  }
  (decision.status == 200 ? admitted_ : refused_)++;
  if (log_) {
    log_("ZAP " + std::string(decision.status == 200 ? "admitted" : "refused") + " " +
         std::string(frame(5)) + " client " + z85_of(frame(6)) + " from " + std::string(frame(3)) +
         " on " + std::string(frame(2)) + ": " +
         (decision.status == 200 ? "role " + decision.user_id : decision.status_text));
  }
  // RFC 27 reply: version, request id, status code, status text, user id, metadata.
  const std::string status = std::to_string(decision.status);
  std::array<zmq::const_buffer, 6> reply{
      zmq::buffer(kZapVersion),          zmq::buffer(frame(1)),         zmq::buffer(status),
      zmq::buffer(decision.status_text), zmq::buffer(decision.user_id), zmq::const_buffer{}};
  zmq::send_multipart(socket, reply);
}

}  // namespace sph::net
