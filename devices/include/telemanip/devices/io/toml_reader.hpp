#pragma once
// Reading a device's TOML configuration file: sections whose unknown keys are errors, and
// numbers checked against their ranges; every failure is one ConfigError line naming the file
// and the key (the SDH2 hand file, the PHANTOM file).
#include <toml++/toml.h>

#include <array>
#include <cstdint>
#include <initializer_list>
#include <sstream>
#include <string>

#include "telemanip/common/config_error.hpp"

namespace telemanip::devices::io {

class TomlReader {
 public:
  TomlReader(const toml::table& t, std::string source) : t_(t), source_(std::move(source)) {}

  [[noreturn]] void fail(const std::string& key, const std::string& why) const {
    throw ConfigError(source_ + ": " + key + ": " + why);
  }
  const toml::table* section(const char* name, std::initializer_list<const char*> keys) {
    const auto* s = t_[name].as_table();
    if (!s) return nullptr;
    for (const auto& [k, v] : *s) {
      bool known = false;
      for (const char* key : keys) known = known || k.str() == key;
      if (!known) fail(std::string(name) + "." + std::string(k.str()), "unknown key");
    }
    return s;
  }
  void number(const toml::table* s, const char* sec, const char* key, double& out, double lo, double hi) {
    if (!s || !(*s)[key]) return;
    const auto v = (*s)[key].value<double>();
    if (!v || !(*v >= lo && *v <= hi)) {
      fail(std::string(sec) + "." + key, "expected a number in [" + num(lo) + ", " + num(hi) + "]");
    }
    out = *v;
  }
  void integer(const toml::table* s, const char* sec, const char* key, int& out, int lo, int hi) {
    if (!s || !(*s)[key]) return;
    const auto v = (*s)[key].value<std::int64_t>();
    if (!v || *v < lo || *v > hi)
      fail(std::string(sec) + "." + key,
           "expected an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
    out = static_cast<int>(*v);
  }
  template <std::size_t N>
  void numbers(const toml::table* s, const char* sec, const char* key, std::array<double, N>& out, double lo,
               double hi) {
    if (!s || !(*s)[key]) return;
    const auto* a = (*s)[key].as_array();
    if (!a || a->size() != N) fail(std::string(sec) + "." + key, "expected " + std::to_string(N) + " numbers");
    for (std::size_t i = 0; i < N; ++i) {
      const auto v = (*a)[i].value<double>();
      if (!v || !(*v >= lo && *v <= hi))
        fail(std::string(sec) + "." + key, "values must be in [" + num(lo) + ", " + num(hi) + "]");
      out[i] = *v;
    }
  }
  void text(const toml::table* s, const char* key, std::string& out) {
    if (s && (*s)[key]) out = (*s)[key].value_or(out);
  }
  void flag(const toml::table* s, const char* key, bool& out) {
    if (s && (*s)[key]) out = (*s)[key].value_or(out);
  }

 private:
  static std::string num(double v) {
    std::ostringstream o;
    o << v;
    return o.str();
  }
  const toml::table& t_;
  std::string source_;
};

// The file parsed, its top-level keys all among `sections`; throws ConfigError naming it.
toml::table parse_toml_sections(const std::string& text, const std::string& source,
                                std::initializer_list<const char*> sections);
// A configuration file's text; throws ConfigError "PATH: cannot read the WHAT".
std::string read_config_file(const std::string& path, const std::string& what);

}  // namespace telemanip::devices::io
