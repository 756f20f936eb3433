// open_bus(): the URI dispatcher (docs/design.md §3.4). Each backend lives in its own can_bus_<name>.cpp.
#include "heave/common/can_bus.hpp"

#include <stdexcept>
#include <string>

#include "can_bus_internal.hpp"

namespace heave::can {

std::unique_ptr<Bus> open_bus(std::string_view uri) {
  const auto colon = uri.find(':');
  const std::string_view scheme = colon == std::string_view::npos ? uri : uri.substr(0, colon);
  const std::string_view rest = colon == std::string_view::npos ? std::string_view{} : uri.substr(colon + 1);
  const std::string expected = "expected socketcan:IFNAME, unix:@NAME or inproc:NAME";
  if (colon == std::string_view::npos || rest.empty())
    throw std::invalid_argument("bus URI \"" + std::string(uri) + "\" has no scheme or name; " + expected);
  if (scheme == "socketcan") return detail::open_socketcan(uri, rest);
  if (scheme == "unix") return detail::open_unix_client(uri, rest);
  if (scheme == "inproc") return detail::open_inproc(uri, rest);
  throw std::invalid_argument("bus URI \"" + std::string(uri) + "\" has unknown scheme \"" + std::string(scheme) +
                              "\"; " + expected);
}

}  // namespace heave::can
