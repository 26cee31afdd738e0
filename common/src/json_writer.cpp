#include "telemanip/common/json_writer.hpp"

#include <cmath>
#include <cstdio>
#include <fstream>

#include <fmt/format.h>

#include "telemanip/common/config_error.hpp"
#include "telemanip/common/latency_histogram.hpp"

namespace telemanip {
namespace {
std::string quote(const std::string& s) {
  std::string out = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') {
      out += '\\';
      out += c;
    } else if (static_cast<unsigned char>(c) < 0x20) {
      out += fmt::format("\\u{:04x}", static_cast<int>(c));
    } else {
      out += c;
    }
  }
  return out + "\"";
}
}  // namespace

JsonObject& JsonObject::add(const std::string& key, double value) {
  fields_.emplace_back(key, std::isfinite(value) ? fmt::format("{:.9g}", value) : "null");
  order_.emplace_back(key, 0);
  return *this;
}
JsonObject& JsonObject::add(const std::string& key, std::int64_t value) {
  fields_.emplace_back(key, std::to_string(value));
  order_.emplace_back(key, 0);
  return *this;
}
JsonObject& JsonObject::add(const std::string& key, std::uint64_t value) {
  fields_.emplace_back(key, std::to_string(value));
  order_.emplace_back(key, 0);
  return *this;
}
JsonObject& JsonObject::add(const std::string& key, bool value) {
  fields_.emplace_back(key, value ? "true" : "false");
  order_.emplace_back(key, 0);
  return *this;
}
JsonObject& JsonObject::add(const std::string& key, const std::string& value) {
  fields_.emplace_back(key, quote(value));
  order_.emplace_back(key, 0);
  return *this;
}
JsonObject& JsonObject::add(const std::string& key, const std::vector<double>& values) {
  std::string a = "[";
  for (std::size_t i = 0; i < values.size(); ++i) {
    a += (i ? ", " : "") + (std::isfinite(values[i]) ? fmt::format("{:.9g}", values[i]) : std::string("null"));
  }
  fields_.emplace_back(key, a + "]");
  order_.emplace_back(key, 0);
  return *this;
}
JsonObject& JsonObject::add(const std::string& key, const JsonObject& value) {
  children_.emplace_back(key, value);
  order_.emplace_back(key, 1);
  return *this;
}

std::string JsonObject::str(int indent) const {
  const std::string pad(static_cast<std::size_t>(indent + 2), ' ');
  std::string out = "{\n";
  std::size_t fi = 0, ci = 0;
  for (std::size_t i = 0; i < order_.size(); ++i) {
    out += pad + quote(order_[i].first) + ": ";
    if (order_[i].second == 0) {
      out += fields_[fi++].second;
    } else {
      out += children_[ci++].second.str(indent + 2);
    }
    out += i + 1 < order_.size() ? ",\n" : "\n";
  }
  return out + std::string(static_cast<std::size_t>(indent), ' ') + "}";
}

JsonObject loop_lateness_json(const LatencyHistogram& lateness, std::uint64_t overruns) {
  JsonObject loop;
  loop.add("ticks", lateness.count())
      .add("lateness_p50_us", lateness.percentile_us(0.5))
      .add("lateness_p99_us", lateness.percentile_us(0.99))
      .add("lateness_p999_us", lateness.percentile_us(0.999))
      .add("lateness_max_us", lateness.max_us())
      .add("overruns", overruns);
  return loop;
}

void write_text_file_atomically(const std::string& path, const std::string& text) {
  const std::string tmp = path + ".tmp";
  {
    std::ofstream f(tmp, std::ios::trunc);
    if (!f) throw ConfigError("cannot write " + tmp);
    f << text;
    if (!f.flush()) throw ConfigError("cannot write " + tmp);
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) throw ConfigError("cannot rename " + tmp);
}

}  // namespace telemanip
