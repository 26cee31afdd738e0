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

// Runs body(); a ConfigError (or any std::exception escaping set-up) becomes
// "<program>: error: <what>" on stderr and exit code 2.
int run_guarded(const char* program, const std::function<int()>& body);

}  // namespace telemanip
