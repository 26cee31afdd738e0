#include "telemanip/common/json_fields.hpp"

#include <fmt/format.h>

#include <cmath>
#include <iterator>

namespace telemanip {

void append_json_string(std::string& out, std::string_view s) {
  out += '"';
  for (char c : s) {
    if (c == '"' || c == '\\') out += '\\';
    if (static_cast<unsigned char>(c) < 0x20) {
      fmt::format_to(std::back_inserter(out), "\\u{:04x}", static_cast<unsigned>(c));
      continue;
    }
    out += c;
  }
  out += '"';
}

void JsonFields::clear() {
  out_.clear();
  depth_ = 0;
  first_[0] = true;
  out_ += mode_ == Mode::kSchema ? R"({"type":"object","properties":{)" : "{";
}

void JsonFields::key(std::string_view name) {
  if (!first_[depth_]) out_ += ',';
  first_[depth_] = false;
  append_json_string(out_, name);
  out_ += ':';
}

void JsonFields::schema_field(std::string_view name, std::string_view type, std::string_view description,
                              std::string_view items, std::string_view content_encoding) {
  key(name);
  out_ += R"({"type":")";
  out_ += type;
  out_ += '"';
  if (!items.empty()) {
    out_ += R"(,"items":{"type":")";
    out_ += items;
    out_ += R"("})";
  }
  if (!content_encoding.empty()) {
    out_ += R"(,"contentEncoding":")";
    out_ += content_encoding;
    out_ += '"';
  }
  out_ += R"(,"description":)";
  append_json_string(out_, description);
  out_ += '}';
}

JsonFields& JsonFields::number(std::string_view name, double v, std::string_view unit, std::string_view meaning) {
  if (mode_ == Mode::kSchema) {
    schema_field(name, "number", fmt::format("{} [{}]", meaning, unit));
  } else if (std::isfinite(v)) {
    key(name);
    // The shortest text that reads back as the same double: a replay sees the recorded bits.
    fmt::format_to(std::back_inserter(out_), "{}", v);
  }
  return *this;
}

template <typename I>
JsonFields& JsonFields::whole_number(std::string_view name, I v, std::string_view meaning) {
  if (mode_ == Mode::kSchema) {
    schema_field(name, "integer", meaning);
  } else {
    key(name);
    fmt::format_to(std::back_inserter(out_), "{}", v);
  }
  return *this;
}

JsonFields& JsonFields::integer(std::string_view name, std::int64_t v, std::string_view meaning) {
  return whole_number(name, v, meaning);
}

JsonFields& JsonFields::unsigned_integer(std::string_view name, std::uint64_t v, std::string_view meaning) {
  return whole_number(name, v, meaning);  // a session id needs all 64 bits
}

JsonFields& JsonFields::boolean(std::string_view name, bool v, std::string_view meaning) {
  if (mode_ == Mode::kSchema) {
    schema_field(name, "boolean", meaning);
  } else {
    key(name);
    out_ += v ? "true" : "false";
  }
  return *this;
}

JsonFields& JsonFields::text(std::string_view name, std::string_view v, std::string_view meaning) {
  if (mode_ == Mode::kSchema) {
    schema_field(name, "string", meaning);
  } else {
    key(name);
    append_json_string(out_, v);
  }
  return *this;
}

JsonFields& JsonFields::numbers(std::string_view name, std::span<const double> v, std::string_view unit,
                                std::string_view meaning) {
  if (mode_ == Mode::kSchema) {
    schema_field(name, "array", fmt::format("{} [{}]", meaning, unit), "number");
    return *this;
  }
  key(name);
  out_ += '[';
  for (std::size_t i = 0; i < v.size(); ++i) {
    if (i) out_ += ',';
    fmt::format_to(std::back_inserter(out_), "{}", std::isfinite(v[i]) ? v[i] : 0.0);
  }
  out_ += ']';
  return *this;
}

JsonFields& JsonFields::integers(std::string_view name, std::span<const std::uint16_t> v, std::string_view meaning) {
  if (mode_ == Mode::kSchema) {
    schema_field(name, "array", meaning, "integer");
    return *this;
  }
  key(name);
  out_ += '[';
  for (std::size_t i = 0; i < v.size(); ++i) {
    if (i) out_ += ',';
    fmt::format_to(std::back_inserter(out_), "{}", v[i]);
  }
  out_ += ']';
  return *this;
}

JsonFields& JsonFields::base64(std::string_view name, std::span<const std::uint8_t> v, std::string_view meaning) {
  if (mode_ == Mode::kSchema) {
    schema_field(name, "string", meaning, {}, "base64");
    return *this;
  }
  static constexpr char kAlphabet[] = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  key(name);
  out_ += '"';
  for (std::size_t i = 0; i < v.size(); i += 3) {
    const std::uint32_t n = (std::uint32_t{v[i]} << 16) | (i + 1 < v.size() ? std::uint32_t{v[i + 1]} << 8 : 0u) |
                            (i + 2 < v.size() ? std::uint32_t{v[i + 2]} : 0u);
    out_ += kAlphabet[(n >> 18) & 63];
    out_ += kAlphabet[(n >> 12) & 63];
    out_ += i + 1 < v.size() ? kAlphabet[(n >> 6) & 63] : '=';
    out_ += i + 2 < v.size() ? kAlphabet[n & 63] : '=';
  }
  out_ += '"';
  return *this;
}

JsonFields& JsonFields::begin(std::string_view name, std::string_view meaning) {
  key(name);
  if (mode_ == Mode::kSchema) {
    out_ += R"({"type":"object","description":)";
    append_json_string(out_, meaning);
    out_ += R"(,"properties":{)";
  } else {
    out_ += '{';
  }
  if (depth_ + 1 < static_cast<int>(std::size(first_))) ++depth_;
  first_[depth_] = true;
  return *this;
}

JsonFields& JsonFields::end() {
  out_ += mode_ == Mode::kSchema ? "}}" : "}";
  if (depth_ > 0) --depth_;
  return *this;
}

std::string_view JsonFields::finish() {
  while (depth_ > 0) end();
  out_ += mode_ == Mode::kSchema ? "}}" : "}";
  return out_;
}

}  // namespace telemanip
