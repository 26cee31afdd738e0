#include "sdh2_firmware.hpp"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdio>

namespace telemanip::emulator {

using namespace devices::sdh2;

Sdh2Firmware::Sdh2Firmware(const AxisValues& start_deg)
    : target_(start_deg), goal_(start_deg), setpoint_(start_deg), measured_(start_deg) {
  velocity_.fill(40.0);
  acceleration_.fill(100.0);
  ilim_.fill(0.5);
  igrip_.fill(0.5);
  ihold_.fill(0.1);
  power_.fill(0.0);  // motors off after power-up
}

void Sdh2Firmware::set_measured(const AxisValues& pos_deg, const AxisValues& vel_deg_s) {
  measured_ = pos_deg;
  measured_vel_ = vel_deg_s;
}

bool Sdh2Firmware::in_range(int axis, double deg) const {
  return axis == 0 ? deg >= 0.0 && deg <= 90.0 : deg >= -90.0 && deg <= 90.0;
}

std::string Sdh2Firmware::error(int code) {
  ++errors_;
  return "E" + std::to_string(code) + "\r\n";
}

std::string Sdh2Firmware::values_reply(std::string_view echo, const AxisValues& v, int count) {
  std::string out(echo);
  out += '=';
  char num[32];
  for (int a = 0; a < count; ++a) {
    std::snprintf(num, sizeof num, a == 0 ? "%.3f" : ",%.3f", v[a]);
    out += num;
  }
  out += "\r\n";
  return out;
}

void Sdh2Firmware::tick(double dt_s) {
  for (int a = 0; a < kAxes; ++a) {
    if (power_[a] == 0.0 || (faults.refuse_mask >> a) & 1u) continue;  // no torque / a stuck motor
    const double v = std::min(velocity_[a], kVelocityLimit_deg_s[a]);
    const double step = v * dt_s;
    setpoint_[a] += std::clamp(goal_[a] - setpoint_[a], -step, step);
  }
}

namespace {
std::string_view trim(std::string_view s) {
  while (!s.empty() && std::isspace(static_cast<unsigned char>(s.front()))) s.remove_prefix(1);
  while (!s.empty() && std::isspace(static_cast<unsigned char>(s.back()))) s.remove_suffix(1);
  return s;
}

bool parse_number(std::string_view s, double& v) {
  s = trim(s);
  if (!s.empty() && s.front() == '+') s.remove_prefix(1);
  const auto r = std::from_chars(s.data(), s.data() + s.size(), v);
  return !s.empty() && r.ec == std::errc{} && r.ptr == s.data() + s.size() && std::isfinite(v);
}

// Commands that take one value for the whole hand.
bool name_is_scalar(std::string_view name) {
  return name == "con" || name == "CON" || name == "vp" || name == "VP";
}

std::string upper(std::string_view s) {
  std::string u(s);
  for (auto& c : u) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  return u;
}
}  // namespace

std::string Sdh2Firmware::handle(std::string_view raw, bool overlong) {
  if (overlong) return error(kErrLineTooLong);
  std::string_view line = trim(raw);
  if (line.empty()) return {};  // " \r\n" ends a half-sent command: no reply
  ++commands_;
  if (faults.error_replies > 0) {
    --faults.error_replies;
    return error(faults.error_code);
  }
  // name[(axis)][=v0,...]
  const std::size_t eq = line.find('=');
  std::string_view head = trim(line.substr(0, eq));
  const bool set = eq != std::string_view::npos;
  int axis = -1;
  if (const auto paren = head.find('('); paren != std::string_view::npos) {
    const auto close = head.find(')', paren);
    if (close == std::string_view::npos) return error(kErrFormat);
    const auto r = std::from_chars(head.data() + paren + 1, head.data() + close, axis);
    if (r.ec != std::errc{} || axis < 0 || axis >= kAxes) return error(kErrRange);
    head = head.substr(0, paren);
  }
  std::string name(head);
  for (auto& c : name) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  const std::string echo = upper(trim(line.substr(0, eq)));

  AxisValues args{};
  int nargs = 0;
  if (set) {
    std::string_view rest = line.substr(eq + 1);
    while (true) {
      const auto comma = rest.find(',');
      if (nargs >= kAxes || !parse_number(rest.substr(0, comma), args[nargs])) return error(kErrFormat);
      ++nargs;
      if (comma == std::string_view::npos) break;
      rest = rest.substr(comma + 1);
    }
    const bool scalar = name_is_scalar(head);
    const int want = axis >= 0 || scalar ? 1 : kAxes;
    if (nargs != want) return error(kErrNotEnoughParams);
  }
  const auto query_only = [&]() { return set ? error(kErrNoParamsExpected) : std::string(); };

  // Per-axis value tables: get and set in the same forms.
  AxisValues* table = nullptr;
  double lo = -1e9, hi = 1e9;
  if (name == "p") table = &target_;
  if (name == "v") table = &velocity_, lo = 0.0;  // pose mode: no negative velocities (#91)
  if (name == "a") table = &acceleration_, lo = 0.0;
  if (name == "ilim") table = &ilim_, lo = 0.0, hi = 1.0;
  if (name == "igrip") table = &igrip_, lo = 0.0, hi = 1.0;
  if (name == "ihold") table = &ihold_, lo = 0.0, hi = 1.0;
  if (name == "power") table = &power_, lo = 0.0, hi = 1.0;
  if (table) {
    if (set) {
      for (int i = 0; i < nargs; ++i) {
        const int a = axis >= 0 ? axis : i;
        const bool ok = name == "p"   ? in_range(a, args[i])
                        : name == "v" ? args[i] >= lo && args[i] <= kVelocityLimit_deg_s[a]
                                      : args[i] >= lo && args[i] <= hi;
        if (!ok) return error(kErrRange);
      }
      for (int i = 0; i < nargs; ++i) (*table)[axis >= 0 ? axis : i] = args[i];
      if (name == "power") {
        for (int a = 0; a < kAxes; ++a) {
          if (power_[a] == 0.0) goal_[a] = setpoint_[a] = measured_[a];  // no torque: it stays
        }
      }
    }
    if (axis >= 0) {
      AxisValues one{};
      one[0] = (*table)[axis];
      return values_reply(echo, one, 1);
    }
    return values_reply(echo, *table);
  }
  if (name == "tpap") {  // targets in, actual angles out, one round trip
    if (!set || axis >= 0) return error(kErrNotEnoughParams);
    for (int a = 0; a < kAxes; ++a) {
      if (!in_range(a, args[a])) return error(kErrRange);
    }
    target_ = args;
    return values_reply(echo, measured_);
  }
  if (name == "pos") return set ? query_only() : values_reply(echo, measured_);
  if (name == "vel") return set ? query_only() : values_reply(echo, measured_vel_);
  if (name == "vlim") return set ? query_only() : values_reply(echo, kVelocityLimit_deg_s);
  if (name == "alim") return set ? query_only() : values_reply(echo, kAccelerationLimit_deg_s2);
  if (name == "ver") return set ? query_only() : "VER=0.0.3.3\r\n";
  if (name == "m") {  // start the move to the targets; returns the planned duration [s]
    if (set) return error(kErrNoParamsExpected);
    if (con_ != 0) return error(kErrFormat);
    double duration = 0.0;
    for (int a = 0; a < kAxes; ++a) {
      if (power_[a] == 0.0) continue;
      goal_[a] = target_[a];
      const double v = std::max(1e-6, std::min(velocity_[a], kVelocityLimit_deg_s[a]));
      duration = std::max(duration, std::abs(goal_[a] - setpoint_[a]) / v);
    }
    char buf[32];
    std::snprintf(buf, sizeof buf, "M=%.3f\r\n", duration);
    return buf;
  }
  if (name == "stop") {
    if (set) return error(kErrNoParamsExpected);
    goal_ = setpoint_;
    return "STOP\r\n";
  }
  if (name == "con") {
    if (set) {
      // The range is checked on the double: a huge value must not reach the int conversion
      // (fuzz_sdh2_replies found con=1e13).
      if (nargs != 1 || !(args[0] == 0.0 || args[0] == 1.0 || args[0] == 2.0)) return error(kErrRange);
      const int mode = static_cast<int>(args[0]);
      if (mode != con_) {  // switching resets the targets (fw >= 0.0.2.7)
        target_.fill(0.0);
        velocity_.fill(mode == 0 ? 40.0 : 0.0);
        acceleration_.fill(100.0);
      }
      con_ = mode;
    }
    char buf[16];
    std::snprintf(buf, sizeof buf, "CON=%d\r\n", con_);
    return buf;
  }
  if (name == "state") {
    if (set) return error(kErrNoParamsExpected);
    AxisValues s{};
    for (int a = 0; a < kAxes; ++a) {
      s[a] = power_[a] == 0.0 ? 6.0 : (faults.refuse_mask >> a) & 1u ? 4.0 : setpoint_[a] != goal_[a] ? 1.0 : 0.0;
    }
    std::string out = "STATE=";
    for (int a = 0; a < kAxes; ++a) out += (a ? "," : "") + std::to_string(static_cast<int>(s[a]));
    return out + "\r\n";
  }
  if (name == "temp") return set ? query_only() : "TEMP=38.0,38.5,39.0,37.5,37.0,38.5,39.5,45.0,41.0\r\n";
  return error(kErrCommandUnknown);
}

}  // namespace telemanip::emulator
