#include "telemanip/common/endpoint.hpp"

#include <charconv>

#include "telemanip/common/config_error.hpp"

namespace telemanip {

std::string Endpoint::to_string() const {
  if (address.find(':') != std::string::npos) return "[" + address + "]:" + std::to_string(port);
  return address + ":" + std::to_string(port);
}

Endpoint parse_endpoint(const std::string& text, bool allow_port_zero) {
  const auto colon = text.rfind(':');
  if (colon == std::string::npos || colon == 0 || colon + 1 == text.size()) {
    throw ConfigError("'" + text + "' is not ADDR:PORT");
  }
  std::string address = text.substr(0, colon);
  if (address.size() >= 2 && address.front() == '[' && address.back() == ']') {
    address = address.substr(1, address.size() - 2);
  }
  const std::string port_text = text.substr(colon + 1);
  unsigned port = 0;
  const auto [end, ec] = std::from_chars(port_text.data(), port_text.data() + port_text.size(), port);
  if (ec != std::errc{} || end != port_text.data() + port_text.size() || port > 65535 ||
      (port == 0 && !allow_port_zero)) {
    throw ConfigError("'" + text + "': port must be 1..65535");
  }
  return Endpoint{address, static_cast<std::uint16_t>(port)};
}

}  // namespace telemanip
