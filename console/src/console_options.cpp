#include "telemanip/console/console_options.hpp"

#include "telemanip/common/config_error.hpp"

namespace telemanip::console {

void add_console_options(CLI::App& app, ConsoleCli& cli) {
  app.add_option("--console", cli.bind,
                 "serve the live operator console (read-only) on ADDR:PORT, e.g. 127.0.0.1:8080 (port 0: any); "
                 "off by default; a non-loopback address needs --key-file (the page then needs the printed token)");
  app.add_option("--console-max-clients", cli.max_clients, "console WebSocket clients at once")->capture_default_str();
  app.add_option("--console-rate-hz", cli.rate_hz, "console frames per second")->capture_default_str();
}

std::optional<ConsoleOptions> finish_console_options(const ConsoleCli& cli, const unsigned char* key,
                                                     std::size_t key_size) {
  if (cli.bind.empty()) return std::nullopt;
  ConsoleOptions o;
  o.bind = parse_endpoint(cli.bind, true);
  o.max_clients = cli.max_clients;
  o.frame_rate_hz = cli.rate_hz;
  o.web_root = console_web_dir();
  if (key != nullptr) {
    o.token = console_token(key, key_size);
  } else if (!is_loopback_address(o.bind.address)) {
    throw ConfigError("--console " + cli.bind +
                      " is not a loopback address: that needs --key-file (the page is then "
                      "opened with a token derived from the key); use 127.0.0.1 and an SSH tunnel otherwise");
  }
  if (cli.max_clients < 1 || cli.max_clients > 1000) throw ConfigError("--console-max-clients must be in [1, 1000]");
  if (!(cli.rate_hz > 0 && cli.rate_hz <= 240)) throw ConfigError("--console-rate-hz must be in (0, 240]");
  return o;
}

}  // namespace telemanip::console
