#include "fault_plan.hpp"

#include <cstdlib>
#include <sstream>

#include "telemanip/common/config_error.hpp"

namespace telemanip::emulator {

const char* to_string(FaultKind k) {
  switch (k) {
    case FaultKind::kClose:
      return "close";
    case FaultKind::kStall:
      return "stall";
    case FaultKind::kGarbage:
      return "garbage";
    case FaultKind::kDrop:
      return "drop";
    case FaultKind::kCrc:
      return "crc";
    case FaultKind::kRle:
      return "rle";
    case FaultKind::kError:
      return "error";
    case FaultKind::kRefuse:
      return "refuse";
  }
  return "?";
}

namespace {
double number(const std::string& s, const std::string& spec) {
  char* end = nullptr;
  const double v = std::strtod(s.c_str(), &end);
  if (s.empty() || *end != '\0' || !(v >= 0.0))
    throw ConfigError("--fault " + spec + ": '" + s + "' is not a number >= 0");
  return v;
}
}  // namespace

Fault parse_fault(const std::string& spec) {
  std::vector<std::string> f;
  std::stringstream ss(spec);
  for (std::string part; std::getline(ss, part, ':');) f.push_back(part);
  if (f.size() < 3 || f.size() > 5) throw ConfigError("--fault " + spec + ": expected T:DEVICE:KIND[:DURATION[:RATE]]");
  Fault x;
  x.at_s = number(f[0], spec);
  if (f[1] == "sdh2") {
    x.device = FaultDevice::kSdh2;
  } else if (f[1] == "dsa") {
    x.device = FaultDevice::kDsa;
  } else {
    throw ConfigError("--fault " + spec + ": device must be sdh2 or dsa");
  }
  struct Default {
    FaultKind kind;
    double duration_s, rate;
    bool sdh2, dsa;
  };
  static const std::pair<const char*, Default> kinds[] = {
      {"close", {FaultKind::kClose, 2.0, 0.0, true, true}},
      {"stall", {FaultKind::kStall, 1.0, 0.0, true, true}},
      {"garbage", {FaultKind::kGarbage, 2.0, 0.02, true, true}},
      {"drop", {FaultKind::kDrop, 2.0, 0.01, true, true}},
      {"crc", {FaultKind::kCrc, 5.0, 0.1, false, true}},
      {"rle", {FaultKind::kRle, 5.0, 0.1, false, true}},
      {"error", {FaultKind::kError, 0.0, 0.03, true, false}},
      {"refuse", {FaultKind::kRefuse, 2.0, 0.0, true, false}},
  };
  bool found = false;
  for (const auto& [name, d] : kinds) {
    if (f[2] != name) continue;
    if ((x.device == FaultDevice::kSdh2 && !d.sdh2) || (x.device == FaultDevice::kDsa && !d.dsa)) {
      throw ConfigError("--fault " + spec + ": " + f[2] + " does not apply to " + f[1]);
    }
    x.kind = d.kind;
    x.duration_s = d.duration_s;
    x.rate = d.rate;
    found = true;
  }
  if (!found) throw ConfigError("--fault " + spec + ": unknown kind '" + f[2] + "'");
  if (f.size() > 3) x.duration_s = number(f[3], spec);
  if (f.size() > 4) x.rate = number(f[4], spec);
  return x;
}

std::vector<Fault> periodic_faults(double every_s, double until_s) {
  static const char* cycle[] = {"sdh2:close",  "dsa:crc",    "sdh2:stall", "dsa:close", "sdh2:garbage",
                                "dsa:garbage", "sdh2:error", "dsa:stall",  "dsa:rle",   "sdh2:drop"};
  std::vector<Fault> out;
  int i = 0;
  for (double t = every_s; t < until_s; t += every_s, ++i) {
    out.push_back(parse_fault(std::to_string(t) + ":" + cycle[i % (sizeof cycle / sizeof *cycle)]));
  }
  return out;
}

}  // namespace telemanip::emulator
