// sphctl record: subscribes to a server (or a relay or a replay) and writes what it publishes to a
// recording (docs/recording.md), starting with the state it asks for, so that the file opens with
// the parameters in effect.
#pragma once

#include <string>
#include <zmq.hpp>

#include "client.h"
#include "recording.h"

namespace sphctl {

struct RecordOptions {
  std::string file;
  double seconds = 0;  // 0: until SIGINT / SIGTERM
  bool mesh = false;
  sph::rec::WriterOptions writer;
};

// Returns sphctl's exit code: 0 recorded, 1 the file could not be written, 3 nothing came from the
// publisher within `timeout_s`.
int record(zmq::context_t& ctx, const std::string& pub, const std::string& cmd, double timeout_s,
           const RecordOptions& options, const sph::net::ClientSecurity& security);

}  // namespace sphctl
