#include <stdexcept>
#include <string_view>

#include "server_config.h"

namespace sph::server {

bool endpoint_is_local(const std::string& endpoint) {
  const std::string_view ep = endpoint;
  if (ep.starts_with("ipc://") || ep.starts_with("inproc://")) return true;
  if (!ep.starts_with("tcp://")) return false;
  // tcp://HOST:PORT; ZeroMQ also accepts an interface name or "*" for HOST, which are not local.
  const std::string_view rest = ep.substr(6);
  const std::size_t colon = rest.rfind(':');
  if (colon == std::string_view::npos) return false;
  const std::string_view host = rest.substr(0, colon);
  return host == "127.0.0.1" || host == "localhost" || host == "[::1]" || host == "::1";
}

void check_endpoint_is_local(const std::string& endpoint) {
  if (!endpoint_is_local(endpoint))
    throw std::runtime_error("endpoint " + endpoint +
                             " would accept other machines; use tcp://127.0.0.1:PORT or ipc://, or "
                             "pass --allow-remote to serve other machines on purpose");
}

}  // namespace sph::server
