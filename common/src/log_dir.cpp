#include <unistd.h>

#include <filesystem>

#include "telemanip/common/config_error.hpp"
#include "telemanip/common/periodic_reporter.hpp"

namespace telemanip {

void prepare_log_dir(const std::string& dir) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) throw ConfigError("log dir '" + dir + "': " + ec.message());
  if (::access(dir.c_str(), W_OK) != 0) throw ConfigError("log dir '" + dir + "' is not writable");
}

}  // namespace telemanip
