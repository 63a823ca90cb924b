// sph-relay: one subscription to an sph-server, served to many viewers (tools/relay/relay.h).
// CLI11 lives only in this file.
#include <pthread.h>

#include <CLI/CLI.hpp>
#include <csignal>
#include <iostream>

#include "relay.h"
#include "security_cli.h"
#include "topics.h"

int main(int argc, char** argv) {
  sph::relay::RelayOptions options;
  options.pub_endpoint = std::string(sph::net::kDefaultPubEndpoint);
  bool allow_remote = false;
  CLI::App app{
      "sph-relay: subscribes once to an sph-server's publish socket and serves any number of "
      "viewers (ZeroMQ's XSUB/XPUB proxy).\nSubscriptions travel upstream (a mesh is built only "
      "while a viewer wants one). Watch-only unless --steer: get is answered with the latest "
      "state, other commands are refused.\nUpstream keys: --curve-key/--server-key (as a "
      "client); downstream: --curve-secret/--allow-steer/--allow-watch (as a server).\nPrints "
      "'listening pub=ENDPOINT cmd=ENDPOINT' once bound."};
  app.add_option("--from", options.from_pub, "the server's publish endpoint")->required();
  app.add_option("--from-cmd", options.from_cmd, "the server's command endpoint (with --steer)");
  app.add_option("--pub", options.pub_endpoint, "publish endpoint for viewers")
      ->capture_default_str();
  app.add_option("--cmd", options.cmd_endpoint,
                 "command endpoint for viewers (default: none; viewers then get no state)");
  app.add_flag("--steer", options.steer, "forward commands to the server (--from-cmd)");
  app.add_flag("--allow-remote", allow_remote,
               "allow endpoints other machines can reach (default: loopback and ipc:// only)");
  app.add_option("--subscriber-queue", options.subscriber_queue,
                 "messages queued per viewer before frames are dropped for it")
      ->check(CLI::Range(1, 10'000))
      ->capture_default_str();
  sph::net::add_client_security_options(app, options.upstream);
  sph::net::add_server_security_options(app, options.downstream);
  CLI11_PARSE(app, argc, argv);

  sigset_t signals;
  sigemptyset(&signals);
  sigaddset(&signals, SIGINT);
  sigaddset(&signals, SIGTERM);
  pthread_sigmask(SIG_BLOCK, &signals, nullptr);
  try {
    for (const std::string& ep : {options.pub_endpoint, options.cmd_endpoint})
      if (!ep.empty() && !allow_remote && !sph::net::is_loopback_endpoint(ep))
        throw std::runtime_error("endpoint " + ep +
                                 " can be reached from other machines: pass --allow-remote");
    sph::relay::Relay relay(options);
    relay.start();
    std::cout << "listening pub=" << relay.pub_endpoint() << " cmd=" << relay.cmd_endpoint()
              << " from=" << options.from_pub << (options.steer ? " steer" : " watch-only")
              << std::endl;
    int signal = 0;
    sigwait(&signals, &signal);
    relay.stop();
    std::cout << "stopped on signal " << signal << std::endl;
  } catch (const std::exception& e) {
    std::cerr << "sph-relay: " << e.what() << std::endl;
    return 1;
  }
  return 0;
}
