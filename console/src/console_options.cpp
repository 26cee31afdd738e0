#include "telemanip/console/console_options.hpp"

#include "telemanip/common/config_error.hpp"

namespace telemanip::console {

void add_console_options(OptionTable& t, ConsoleCli& cli) {
  t.group("operator console");
  t.text("--console", cli.bind, "ADDR:PORT",
         "serve the live operator console (read-only) on ADDR:PORT, e.g. 127.0.0.1:8080 (port 0: any); "
         "off by default; a non-loopback address needs --key-file (the page then needs the printed token)");
  t.integer("--console-max-clients", cli.max_clients, "", Range::closed(1, 1000), "console WebSocket clients at once");
  t.number("--console-rate-hz", cli.rate_hz, "Hz", Range::open_closed(0, 240), "console frames per second");
}

std::optional<ConsoleOptions> finish_console_options(const ConsoleCli& cli, const unsigned char* key,
                                                     std::size_t key_size) {
  if (cli.bind.empty()) return std::nullopt;
  ConsoleOptions o;
  o.bind = parse_endpoint(cli.bind, true);
  o.max_clients = cli.max_clients;
  o.frame_rate_hz = cli.rate_hz;
  o.web_root = console_web_dir();
  o.token = viewer_token("--console", cli.bind, o.bind, key, key_size);
  return o;
}

std::string viewer_token(const std::string& option, const std::string& bind_text, const Endpoint& bind,
                         const unsigned char* key, std::size_t key_size) {
  if (key != nullptr) return console_token(key, key_size);
  if (!is_loopback_address(bind.address)) {
    throw ConfigError(option + " " + bind_text +
                      " is not a loopback address: that needs --key-file (viewers then need a token derived "
                      "from the key); use 127.0.0.1 and an SSH tunnel otherwise");
  }
  return "";
}

}  // namespace telemanip::console
