// Command-line flags for the security options, shared by sph-server, sph-viewer and sphctl so
// every program spells them the same way, and the `keygen` subcommand.
#pragma once

#include <filesystem>
#include <iosfwd>
#include <string>

#include "security.h"

namespace CLI {
class App;
}

namespace sph::net {

// --curve-secret, --allow-steer, --allow-watch, --insecure-open.
void add_server_security_options(CLI::App& app, ServerSecurityOptions& options);

// --curve-key and --server-key (also from SPH_CURVE_KEY / SPH_SERVER_KEY, so a user sets them once
// in the shell profile of the laptop).
void add_client_security_options(CLI::App& app, ClientSecurityOptions& options);

struct KeygenOptions {
  std::string name;                 // file stem: <name>.key, <name>.key_secret
  std::filesystem::path dir = ".";  // where to write them
  bool force = false;               // overwrite an existing pair
};

// Writes a fresh key pair and tells the user what to do with each file. Returns the exit code
// (0 on success; 1 with the reason on `err`).
int run_keygen(const KeygenOptions& options, std::ostream& out, std::ostream& err);

// Adds `keygen NAME [--dir DIR] [--force]` to `app`, filling `options` when parsed. The caller
// then runs it: `if (*keygen) return run_keygen(options, std::cout, std::cerr);`. `options` must
// outlive the parse.
CLI::App* add_keygen_command(CLI::App& app, KeygenOptions& options);

}  // namespace sph::net
