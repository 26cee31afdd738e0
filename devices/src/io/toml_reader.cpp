#include "telemanip/devices/io/toml_reader.hpp"

#include <fstream>

namespace telemanip::devices::io {

toml::table parse_toml_sections(const std::string& text, const std::string& source,
                                std::initializer_list<const char*> sections) {
  toml::table t;
  try {
    t = toml::parse(text, source);
  } catch (const toml::parse_error& e) {
    throw ConfigError(source + ": " + std::string(e.description()));
  }
  std::string names;
  for (const char* s : sections) names += (names.empty() ? "" : ", ") + std::string(s);
  for (const auto& [k, v] : t) {
    bool known = false;
    for (const char* s : sections) known = known || k.str() == s;
    if (!known) throw ConfigError(source + ": " + std::string(k.str()) + ": unknown section (" + names + ")");
  }
  return t;
}

std::string read_config_file(const std::string& path, const std::string& what) {
  std::ifstream in(path);
  if (!in) throw ConfigError(path + ": cannot read the " + what);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

}  // namespace telemanip::devices::io
