#include "telemanip/common/data_dir.hpp"

#include <cstdlib>
#include <filesystem>

namespace telemanip {

std::string shipped_data_dir(const char* env_var, const char* subdir, const char* build_tree_dir) {
  if (const char* env = std::getenv(env_var)) return env;
  std::error_code ec;
  const auto exe = std::filesystem::read_symlink("/proc/self/exe", ec);
  if (!ec) {
    const auto installed = exe.parent_path().parent_path() / "share" / "telemanip" / subdir;
    if (std::filesystem::is_directory(installed, ec)) return installed.string();
  }
  return build_tree_dir;
}

}  // namespace telemanip
