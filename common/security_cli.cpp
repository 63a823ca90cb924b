#include "security_cli.h"

#include <CLI/CLI.hpp>
#include <iostream>

namespace sph::net {

void add_server_security_options(CLI::App& app, ServerSecurityOptions& options) {
  const std::string group = "Security";
  app.add_option("--curve-secret", options.secret_key_file,
                 "Server's secret key file (NAME.key_secret from `sphctl keygen NAME`); turns on "
                 "CURVE encryption and authentication on both sockets")
      ->group(group);
  app.add_option("--allow-steer", options.allow_steer,
                 "File or folder of client public keys (.key) that may steer and watch")
      ->group(group);
  app.add_option("--allow-watch", options.allow_watch,
                 "File or folder of client public keys (.key) that may only watch; their commands "
                 "other than get-state are refused with NOT_ALLOWED")
      ->group(group);
  app.add_flag("--insecure-open", options.insecure_open,
               "Serve non-loopback endpoints without authentication or encryption (only on a "
               "network you trust)")
      ->group(group);
}

void add_client_security_options(CLI::App& app, ClientSecurityOptions& options) {
  const std::string group = "Security";
  app.add_option("--curve-key", options.key_file,
                 "This client's secret key file (NAME.key_secret from `sphctl keygen NAME`)")
      ->envname("SPH_CURVE_KEY")
      ->group(group);
  app.add_option("--server-key", options.server_key_file,
                 "The server's public key file (its .key), needed with --curve-key")
      ->envname("SPH_SERVER_KEY")
      ->group(group);
}

int run_keygen(const KeygenOptions& options, std::ostream& out, std::ostream& err) {
  try {
    const KeyPair keys = generate_key_pair();
    const WrittenKeyFiles files = write_key_pair(keys, options.dir, options.name, options.force);
    out << "public key: " << keys.public_key << "\n"
        << "wrote " << files.public_file.string()
        << " (public: copy it to the other side, into the server's allow-list folder or to the "
           "clients as --server-key)\n"
        << "wrote " << files.secret_file.string()
        << " (secret, mode 0600: stays on this machine, as --curve-secret on a server or "
           "--curve-key on a client)\n";
    return 0;
  } catch (const KeyError& e) {
    err << "sphctl keygen: " << e.what() << "\n";
    return 1;
  }
}

CLI::App* add_keygen_command(CLI::App& app, KeygenOptions& options) {
  CLI::App* sub = app.add_subcommand(
      "keygen",
      "write a CURVE key pair: NAME.key (public) and NAME.key_secret (secret, mode 0600)");
  sub->add_option("name", options.name, "key name, e.g. server or laptop")->required();
  sub->add_option("--dir", options.dir, "folder for the key files (default: current folder)");
  sub->add_flag("--force", options.force, "overwrite an existing key pair of that name");
  return sub;
}

}  // namespace sph::net
