#include "telemanip/devices/sdh2/sdh2_protocol.hpp"

#include <cctype>
#include <charconv>
#include <cstdio>

namespace telemanip::devices::sdh2 {

const char* firmware_error_name(int code) {
  switch (code) {
    case 0:
      return "success";
    case kErrNotEnoughParams:
      return "not enough parameters";
    case kErrNoParamsExpected:
      return "no parameters expected";
    case kErrCommandUnknown:
      return "command unknown";
    case kErrFormat:
      return "format error";
    case kErrRange:
      return "range error";
    case kErrHoming:
      return "homing error";
    case kErrAxisDisabled:
      return "axis disabled";
    case kErrOverTemperature:
      return "over temperature";
    case kErrLineTooLong:
      return "line too long";
    case kErrCrc:
      return "CRC error";
    default:
      return code >= 0 && code <= kErrUnknown ? "firmware error" : "unknown error code";
  }
}

std::size_t format_set_all(std::string_view name, const AxisValues& values, std::span<char> out) {
  std::size_t n = 0;
  auto put = [&](const char* s, std::size_t len) {
    if (n + len > out.size()) return false;
    for (std::size_t i = 0; i < len; ++i) out[n + i] = s[i];
    n += len;
    return true;
  };
  if (!put(name.data(), name.size()) || !put("=", 1)) return 0;
  char num[32];
  for (int a = 0; a < kAxes; ++a) {
    const int len = std::snprintf(num, sizeof num, a == 0 ? "%.3f" : ",%.3f", values[a]);
    if (len <= 0 || !put(num, static_cast<std::size_t>(len))) return 0;
  }
  return put("\r\n", 2) ? n : 0;
}

std::size_t format_query(std::string_view name, std::span<char> out) {
  if (name.size() + 2 > out.size()) return 0;
  for (std::size_t i = 0; i < name.size(); ++i) out[i] = name[i];
  out[name.size()] = '\r';
  out[name.size() + 1] = '\n';
  return name.size() + 2;
}

namespace {
std::string_view trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t')) s.remove_suffix(1);
  return s;
}

bool parse_double(std::string_view s, double& v) {
  s = trim(s);
  if (s.empty()) return false;
  if (s.front() == '+') s.remove_prefix(1);
  const auto r = std::from_chars(s.data(), s.data() + s.size(), v);
  return r.ec == std::errc{} && r.ptr == s.data() + s.size();
}

// The reply's echo of a command: upper-cased, with any "(axis)" kept as sent.
bool echo_matches(std::string_view echo, std::string_view command) {
  if (echo.size() != command.size()) return false;
  for (std::size_t i = 0; i < echo.size(); ++i) {
    if (echo[i] != static_cast<char>(std::toupper(static_cast<unsigned char>(command[i])))) return false;
  }
  return true;
}
}  // namespace

Reply parse_reply(std::string_view line, std::string_view command) {
  Reply r;
  line = trim(line);
  if (!line.empty() && line.front() == '@') {
    r.kind = ReplyKind::kDebug;
    return r;
  }
  if (line.size() >= 2 && line.front() == 'E' && line.find('=') == std::string_view::npos) {
    int code = 0;
    const auto res = std::from_chars(line.data() + 1, line.data() + line.size(), code);
    if (res.ec == std::errc{} && res.ptr == line.data() + line.size()) {
      r.kind = ReplyKind::kError;
      r.error = code;
      return r;
    }
  }
  const std::size_t eq = line.find('=');
  if (eq == std::string_view::npos) return r;  // kMalformed
  if (!echo_matches(trim(line.substr(0, eq)), command)) {
    r.kind = ReplyKind::kMismatch;
    return r;
  }
  std::string_view rest = line.substr(eq + 1);
  while (true) {
    const std::size_t comma = rest.find(',');
    const std::string_view field = rest.substr(0, comma);
    if (r.count >= kMaxValues || !parse_double(field, r.values[r.count])) {
      r.kind = ReplyKind::kMalformed;
      r.count = 0;
      return r;
    }
    ++r.count;
    if (comma == std::string_view::npos) break;
    rest = rest.substr(comma + 1);
  }
  r.kind = ReplyKind::kValues;
  return r;
}

}  // namespace telemanip::devices::sdh2
