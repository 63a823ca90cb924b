// The one builder of command replies (proto/sph.proto, Reply). Every answer the server gives, from
// either thread, starts here: protocol version, request id, and ok or a code with its message.
// The caller attaches the state it has (a fresh make_state on the simulation thread, the latest
// snapshot on the network thread).
#pragma once

#include <cstdint>
#include <optional>
#include <string>

#include "sph.pb.h"
#include "topics.h"

namespace sph::server {

// Why a command failed: the wire code and a message for a person, naming what was wrong.
struct ReplyError {
  v1::ErrorCode code;
  std::string message;
};

inline v1::Reply make_reply(std::uint64_t request_id,
                            const std::optional<ReplyError>& error = std::nullopt) {
  v1::Reply reply;
  reply.set_protocol_version(net::kProtocolVersion);
  reply.set_request_id(request_id);
  reply.set_ok(!error);
  if (error) {
    reply.set_code(error->code);
    reply.set_error(error->message);
  }
  return reply;
}

}  // namespace sph::server
