#pragma once
// The console's command-line options, shared by local_station, remote_station and the runner.
#include <cstdint>
#include <optional>
#include <string>
#include "telemanip/common/option_table.hpp"

#include "telemanip/console/console_server.hpp"

namespace telemanip::console {

struct ConsoleCli {
  std::string bind;  // empty: no console
  int max_clients = 32;
  double rate_hz = 30.0;
};

void add_console_options(OptionTable& table, ConsoleCli& cli);

// nullopt when --console was not given. The page needs the token derived from the key when a
// key is configured; without a key (--insecure) only a loopback bind is allowed, because then
// nothing would keep the rest of the network from reading the console. Throws ConfigError.
std::optional<ConsoleOptions> finish_console_options(const ConsoleCli& cli, const unsigned char* key,
                                                     std::size_t key_size);

// The viewers' rule, the console's and --foxglove's: with a key, the token derived from it;
// without one, "" and only a loopback bind (else ConfigError naming option and what to do).
std::string viewer_token(const std::string& option, const std::string& bind_text, const Endpoint& bind,
                         const unsigned char* key, std::size_t key_size);

}  // namespace telemanip::console
