#pragma once
// The one exception type of the project. Thrown only while a program sets itself up
// (options, files, sockets); main() turns it into one line on stderr and exit code 2.
// Nothing on a 1 kHz path throws.
#include <functional>
#include <stdexcept>
#include <string>

namespace telemanip {

class ConfigError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

constexpr int kExitConfigError = 2;

// Throws ConfigError "--OPTION must be > 0 (got V)" unless v is finite and positive.
void require_positive(const char* option, double v);

// Throws ConfigError "--DELAY_OPTION reaches W s, beyond the bound --BOUND_OPTION = B s that
// condition (3) assumes" when the channel's worst delay exceeds the bound condition (3) is
// checked against. The caller skips it with --allow-unsafe-gains.
void require_delay_within(const char* delay_option, double worst_delay_s, const char* bound_option, double bound_s);

// Runs body(); a ConfigError (or any std::exception escaping set-up) becomes
// "<program>: error: <what>" on stderr and exit code 2.
int run_guarded(const char* program, const std::function<int()>& body);

}  // namespace telemanip
