#pragma once
#include <cstdint>
#include <string>

namespace telemanip {

// "ADDR:PORT" as given on a command line, e.g. "127.0.0.1:47001" or "[::1]:47001".
struct Endpoint {
  std::string address;
  std::uint16_t port = 0;
  std::string to_string() const;
};

// Throws ConfigError naming the text when it is not ADDR:PORT with a port in 1..65535
// (port 0 is accepted only where allow_port_zero, for "any free port").
Endpoint parse_endpoint(const std::string& text, bool allow_port_zero = false);

}  // namespace telemanip
