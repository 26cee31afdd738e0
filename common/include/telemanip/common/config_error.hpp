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

// Exit codes of every program (README, "The programs"): 0 a clean run; 2 bad configuration
// (nothing ran); 3 a run that failed (the local station's link never came up, a device or
// hand fault, a non-finite value caught, a telemetry write error, an unexpected error).
constexpr int kExitOk = 0;
constexpr int kExitConfigError = 2;
constexpr int kExitRunFailed = 3;

// Throws ConfigError "--OPTION must be > 0 (got V)" unless v is finite and positive.
void require_positive(const char* option, double v);

// Throws ConfigError "--DELAY_OPTION reaches W s, beyond the bound --BOUND_OPTION = B s that
// condition (3) assumes" when the channel's worst delay exceeds the bound condition (3) is
// checked against. The caller skips it with --allow-unsafe-gains.
void require_delay_within(const char* delay_option, double worst_delay_s, const char* bound_option, double bound_s);

// Runs body(); a ConfigError becomes "<program>: error: <what>" on stderr and exit code 2, any
// other std::exception the same line and exit code 3.
int run_guarded(const char* program, const std::function<int()>& body);

}  // namespace telemanip
