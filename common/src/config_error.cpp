#include "telemanip/common/config_error.hpp"

#include <cmath>
#include <cstdio>

#include <fmt/format.h>

namespace telemanip {

void require_positive(const char* option, double v) {
  if (!(v > 0.0) || !std::isfinite(v)) throw ConfigError(fmt::format("--{} must be > 0 (got {})", option, v));
}

void require_delay_within(const char* delay_option, double worst_delay_s, const char* bound_option, double bound_s) {
  if (worst_delay_s <= bound_s) return;
  throw ConfigError(
      fmt::format("--{} reaches {} s, beyond the bound --{} = {} s that condition (3) assumes "
                  "(--allow-unsafe-gains to start anyway)",
                  delay_option, worst_delay_s, bound_option, bound_s));
}

int run_guarded(const char* program, const std::function<int()>& body) {
  try {
    return body();
  } catch (const ConfigError& e) {
    std::fprintf(stderr, "%s: error: %s\n", program, e.what());
    return kExitConfigError;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s: error: %s\n", program, e.what());
    return kExitRunFailed;
  }
}

}  // namespace telemanip
