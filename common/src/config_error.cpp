#include "telemanip/common/config_error.hpp"

#include <cstdio>

namespace telemanip {

int run_guarded(const char* program, const std::function<int()>& body) {
  try {
    return body();
  } catch (const ConfigError& e) {
    std::fprintf(stderr, "%s: error: %s\n", program, e.what());
    return kExitConfigError;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s: error: %s\n", program, e.what());
    return kExitConfigError;
  }
}

}  // namespace telemanip
