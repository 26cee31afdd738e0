#include "telemanip/protocol/channel_model.hpp"
#include "telemanip/common/units.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <fstream>
#include <numbers>
#include <sstream>

#include "telemanip/common/config_error.hpp"

namespace telemanip::protocol {
namespace {

double parse_number(const std::string& spec, const std::string& key, const std::string& value) {
  double v = 0.0;
  const auto [end, ec] = std::from_chars(value.data(), value.data() + value.size(), v);
  if (ec != std::errc{} || end != value.data() + value.size() || !std::isfinite(v)) {
    throw ConfigError("delay spec '" + spec + "': " + key + "=" + value + " is not a number");
  }
  return v;
}

std::vector<std::pair<double, double>> load_trace(const std::string& spec, const std::string& path) {
  std::ifstream f(path);
  if (!f) throw ConfigError("delay spec '" + spec + "': cannot read trace file '" + path + "'");
  std::vector<std::pair<double, double>> rows;
  std::string line;
  int line_no = 0;
  while (std::getline(f, line)) {
    ++line_no;
    if (line.empty() || line[0] == '#') continue;
    if (line_no == 1 && line.find_first_of("0123456789") != 0 && line[0] != '-') continue;  // header
    std::stringstream ss(line);
    std::string a, b;
    if (!std::getline(ss, a, ',') || !std::getline(ss, b)) {
      throw ConfigError("trace '" + path + "' line " + std::to_string(line_no) + ": want t_s,delay_s");
    }
    double t = 0, d = 0;
    try {
      t = std::stod(a);
      d = std::stod(b);
    } catch (const std::exception&) {
      throw ConfigError("trace '" + path + "' line " + std::to_string(line_no) + ": not numbers");
    }
    if (!std::isfinite(t) || !std::isfinite(d) || d < 0 || (!rows.empty() && t <= rows.back().first)) {
      throw ConfigError("trace '" + path + "' line " + std::to_string(line_no) +
                        ": times must increase and delays be >= 0");
    }
    rows.emplace_back(t, d);
  }
  if (rows.empty()) throw ConfigError("trace '" + path + "' has no rows");
  return rows;
}

}  // namespace

ChannelSpec parse_channel_spec(const std::string& text_in) {
  std::string text = text_in == "paper" ? std::string(kPaperDelaySpec) : text_in;
  ChannelSpec s;
  s.text = text_in;
  const auto colon = text.find(':');
  const std::string model = text.substr(0, colon);
  if (model == "none")
    s.model = ChannelSpec::Model::kNone;
  else if (model == "constant")
    s.model = ChannelSpec::Model::kConstant;
  else if (model == "bounded")
    s.model = ChannelSpec::Model::kBounded;
  else if (model == "trace")
    s.model = ChannelSpec::Model::kTrace;
  else if (model == "jitter")
    s.model = ChannelSpec::Model::kJitter;
  else
    throw ConfigError("delay spec '" + text_in + "': unknown model '" + model +
                      "' (none, constant, bounded, paper, trace, jitter)");
  bool have_delay = false, have_min = false, have_max = false;
  if (colon != std::string::npos) {
    std::stringstream ss(text.substr(colon + 1));
    std::string item;
    while (std::getline(ss, item, ',')) {
      const auto eq = item.find('=');
      if (eq == std::string::npos) throw ConfigError("delay spec '" + text_in + "': '" + item + "' is not key=value");
      const std::string key = item.substr(0, eq), value = item.substr(eq + 1);
      if (key == "file")
        s.trace_file = value;
      else if (key == "end") {
        if (value != "loop" && value != "hold")
          throw ConfigError("delay spec '" + text_in + "': end must be loop or hold");
        s.trace_loop = value == "loop";
      } else {
        const double v = parse_number(text_in, key, value);
        if (key == "delay") {
          s.delay_s = v;
          have_delay = true;
        } else if (key == "min") {
          s.min_s = v;
          have_min = true;
        } else if (key == "max") {
          s.max_s = v;
          have_max = true;
        } else if (key == "slew")
          s.slew = v;
        else if (key == "period")
          s.period_s = v;
        else if (key == "loss")
          s.loss = v;
        else if (key == "burst")
          s.burst = v;
        else if (key == "dup")
          s.dup = v;
        else if (key == "outage_every")
          s.outage_every_s = v;
        else if (key == "outage_for")
          s.outage_for_s = v;
        else if (key == "seed") {
          if (v < 0 || v != std::floor(v))
            throw ConfigError("delay spec '" + text_in + "': seed must be a whole number >= 0");
          s.seed = static_cast<std::uint64_t>(v);
          s.seed_given = true;
        } else
          throw ConfigError("delay spec '" + text_in + "': unknown key '" + key + "'");
      }
    }
  }
  auto fail = [&](const std::string& why) { throw ConfigError("delay spec '" + text_in + "': " + why); };
  switch (s.model) {
    case ChannelSpec::Model::kNone:
      break;
    case ChannelSpec::Model::kConstant:
      if (!have_delay || s.delay_s < 0) fail("constant needs delay=S >= 0");
      break;
    case ChannelSpec::Model::kBounded:
    case ChannelSpec::Model::kJitter:
      if (!have_min || !have_max || s.min_s < 0 || s.max_s < s.min_s) fail("needs 0 <= min <= max");
      if (s.model == ChannelSpec::Model::kBounded && (s.slew <= 0 || s.slew >= 1)) fail("slew must be in (0, 1) s/s");
      if (s.period_s <= 0) fail("period must be > 0");
      break;
    case ChannelSpec::Model::kTrace:
      if (s.trace_file.empty()) fail("trace needs file=PATH");
      s.trace = load_trace(text_in, s.trace_file);
      break;
  }
  // Durations are bounded so they stay exact in int64 nanoseconds and mean something.
  constexpr double kMaxSpecSeconds = 86400.0;
  for (double v : {s.delay_s, s.min_s, s.max_s, s.period_s, s.outage_every_s, s.outage_for_s}) {
    if (v > kMaxSpecSeconds) fail("durations must be at most 86400 s");
  }
  for (const auto& [t, d] : s.trace) {
    if (d > kMaxSpecSeconds) fail("trace delays must be at most 86400 s");
  }
  if (s.loss < 0 || s.loss >= 1) fail("loss must be in [0, 1)");
  if (s.dup < 0 || s.dup > 1) fail("dup must be in [0, 1]");
  if (s.burst < 1) fail("burst must be >= 1 packet");
  if (s.outage_every_s < 0 || s.outage_for_s < 0 || (s.outage_every_s > 0 && s.outage_for_s >= s.outage_every_s) ||
      ((s.outage_every_s > 0) != (s.outage_for_s > 0))) {
    fail("outages need 0 < outage_for < outage_every");
  }
  return s;
}

ChannelModel::ChannelModel(const ChannelSpec& spec, std::uint64_t seed_salt)
    : spec_(spec), rng_(spec.seed ^ (seed_salt * 0x9E3779B97F4A7C15ull)) {
  if (spec_.model == ChannelSpec::Model::kBounded) {
    // Periods between period and period/4, random phases; then scale the frequencies down
    // if needed so the largest possible slope stays under the slew bound.
    const double half_range = 0.5 * (spec_.max_s - spec_.min_s);
    double amp_sum = 0.0, slope = 0.0;
    for (int i = 0; i < 3; ++i) {
      amp_[i] = 0.5 + uniform01();
      omega_[i] = 2.0 * kPi / (spec_.period_s / (1.0 + 3.0 * uniform01()));
      phase_[i] = 2.0 * kPi * uniform01();
      amp_sum += amp_[i];
    }
    for (int i = 0; i < 3; ++i) {
      amp_[i] *= half_range / amp_sum;
      slope += amp_[i] * omega_[i];
    }
    if (slope > spec_.slew) {
      for (double& w : omega_) w *= spec_.slew / slope;
    }
  }
}

double ChannelModel::uniform01() {
  return static_cast<double>(rng_() >> 11) * (1.0 / 9007199254740992.0);
}

double ChannelModel::bounded_delay(double t_s) const {
  double d = 0.5 * (spec_.min_s + spec_.max_s);
  for (int i = 0; i < 3; ++i) d += amp_[i] * std::sin(omega_[i] * t_s + phase_[i]);
  return std::clamp(d, spec_.min_s, spec_.max_s);
}

double ChannelModel::trace_delay(double t_s) const {
  const auto& tr = spec_.trace;
  const double t0 = tr.front().first, t1 = tr.back().first;
  double t = t_s;
  if (t >= t1) {
    if (!spec_.trace_loop || t1 <= t0) return tr.back().second;
    t = t0 + std::fmod(t - t0, t1 - t0);
  }
  if (t <= t0) return tr.front().second;
  auto it = std::upper_bound(tr.begin(), tr.end(), t,
                             [](double v, const std::pair<double, double>& p) { return v < p.first; });
  const auto& b = *it;
  const auto& a = *(it - 1);
  return a.second + (b.second - a.second) * (t - a.first) / (b.first - a.first);
}

double ChannelModel::delay_at(double t_s) {
  switch (spec_.model) {
    case ChannelSpec::Model::kNone:
      return 0.0;
    case ChannelSpec::Model::kConstant:
      return spec_.delay_s;
    case ChannelSpec::Model::kBounded:
      return bounded_delay(t_s);
    case ChannelSpec::Model::kTrace:
      return trace_delay(t_s);
    case ChannelSpec::Model::kJitter:
      return spec_.min_s + (spec_.max_s - spec_.min_s) * uniform01();
  }
  return 0.0;
}

double ChannelModel::max_delay_s() const {
  switch (spec_.model) {
    case ChannelSpec::Model::kNone:
      return 0.0;
    case ChannelSpec::Model::kConstant:
      return spec_.delay_s;
    case ChannelSpec::Model::kBounded:
    case ChannelSpec::Model::kJitter:
      return spec_.max_s;
    case ChannelSpec::Model::kTrace: {
      double m = 0.0;
      for (const auto& p : spec_.trace) m = std::max(m, p.second);
      return m;
    }
  }
  return 0.0;
}

ChannelDecision ChannelModel::decide(double t_s) {
  ChannelDecision d;
  bool lost = false;
  if (spec_.outage_every_s > 0.0 && std::fmod(t_s, spec_.outage_every_s) >= spec_.outage_every_s - spec_.outage_for_s) {
    d.copies = 0;
    return d;
  }
  if (spec_.loss > 0.0) {
    if (spec_.burst <= 1.0) {
      lost = uniform01() < spec_.loss;
    } else {
      // Gilbert-Elliott with a lossless good state and an all-loss bad state: leaving the bad
      // state with probability 1/L gives mean bursts of L; entering it with p/(L(1-p)) gives a
      // long-run loss rate of p.
      const double p_exit = 1.0 / spec_.burst;
      const double p_enter = spec_.loss / (spec_.burst * (1.0 - spec_.loss));
      burst_bad_ = burst_bad_ ? uniform01() >= p_exit : uniform01() < p_enter;
      lost = burst_bad_;
    }
  }
  if (lost) {
    d.copies = 0;
    return d;
  }
  d.delay_s[0] = delay_at(t_s);
  if (spec_.dup > 0.0 && uniform01() < spec_.dup) {
    d.copies = 2;
    d.delay_s[1] = spec_.model == ChannelSpec::Model::kJitter ? delay_at(t_s) : d.delay_s[0];
  }
  return d;
}

}  // namespace telemanip::protocol
