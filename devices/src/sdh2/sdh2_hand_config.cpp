#include "telemanip/devices/sdh2/sdh2_hand_config.hpp"

#include <toml++/toml.h>
#include <fstream>
#include <numbers>
#include <set>
#include <sstream>

#include "telemanip/common/config_error.hpp"

namespace telemanip::devices {

HandJoints Sdh2HandConfig::pregrasp() const {
  constexpr double k = std::numbers::pi / 180.0;
  const JointPair q{pregrasp_proximal_deg * k, pregrasp_distal_deg * k};
  return {q, q};
}

namespace {
class Reader {
 public:
  Reader(const toml::table& t, std::string source) : t_(t), source_(std::move(source)) {}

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
}  // namespace

Sdh2HandConfig parse_sdh2_hand_config(const std::string& text, const std::string& source) {
  toml::table t;
  try {
    t = toml::parse(text, source);
  } catch (const toml::parse_error& e) {
    throw ConfigError(source + ": " + std::string(e.description()));
  }
  for (const auto& [k, v] : t) {
    if (k.str() != "sdh2" && k.str() != "dsa")
      throw ConfigError(source + ": " + std::string(k.str()) + ": unknown section (sdh2, dsa)");
  }
  Sdh2HandConfig c;
  Reader r(t, source);
  const auto* h =
      r.section("sdh2", {"port", "base_deg", "left_axes", "right_axes", "left_sign", "right_sign", "velocity_deg_s",
                         "current_limit_a", "grip_current_a", "hold_current_a", "pregrasp_proximal_deg",
                         "pregrasp_distal_deg", "reply_timeout_ms", "failures_to_fault", "behind_deg",
                         "follow_error_deg", "follow_time_s", "current_ramp_s", "reconnect_period_s"});
  r.text(h, "port", c.sdh2_port);
  r.number(h, "sdh2", "base_deg", c.base_deg, 0, 90);
  std::array<double, 2> axes[2] = {{1, 2}, {5, 6}};
  r.numbers(h, "sdh2", "left_axes", axes[0], 1, 6);
  r.numbers(h, "sdh2", "right_axes", axes[1], 1, 6);
  std::array<double, 2> signs[2] = {{1, 1}, {1, 1}};
  r.numbers(h, "sdh2", "left_sign", signs[0], -1, 1);
  r.numbers(h, "sdh2", "right_sign", signs[1], -1, 1);
  std::set<int> used;
  for (int f = 0; f < 2; ++f) {
    for (int j = 0; j < 2; ++j) {
      c.pinch[f].axes[j] = static_cast<int>(axes[f][j]);
      if (axes[f][j] != c.pinch[f].axes[j] || !used.insert(c.pinch[f].axes[j]).second) {
        r.fail("sdh2.left_axes/right_axes", "four different whole axis numbers 1..6 expected");
      }
      if (signs[f][j] != 1.0 && signs[f][j] != -1.0) r.fail("sdh2.left_sign/right_sign", "each sign is 1 or -1");
      c.pinch[f].sign[j] = signs[f][j];
    }
  }
  r.numbers(h, "sdh2", "velocity_deg_s", c.velocity_deg_s, 0.1, 200);
  r.numbers(h, "sdh2", "current_limit_a", c.current_limit_a, 0, 1);
  r.numbers(h, "sdh2", "grip_current_a", c.grip_current_a, 0, 1);
  r.numbers(h, "sdh2", "hold_current_a", c.hold_current_a, 0, 1);
  r.number(h, "sdh2", "pregrasp_proximal_deg", c.pregrasp_proximal_deg, -90, 90);
  r.number(h, "sdh2", "pregrasp_distal_deg", c.pregrasp_distal_deg, -90, 90);
  r.number(h, "sdh2", "reply_timeout_ms", c.reply_timeout_ms, 10, 5000);
  r.integer(h, "sdh2", "failures_to_fault", c.failures_to_fault, 1, 100);
  r.number(h, "sdh2", "behind_deg", c.behind_deg, 0.1, 90);
  r.number(h, "sdh2", "follow_error_deg", c.follow_error_deg, 0.5, 90);
  if (c.behind_deg > c.follow_error_deg) r.fail("sdh2.behind_deg", "at most follow_error_deg");
  r.number(h, "sdh2", "follow_time_s", c.follow_time_s, 0.05, 10);
  r.number(h, "sdh2", "current_ramp_s", c.current_ramp_s, 0, 10);
  r.number(h, "sdh2", "reconnect_period_s", c.reconnect_period_s, 0.05, 60);

  const auto* d =
      r.section("dsa", {"port", "left_matrix", "right_matrix", "mirror_columns", "newton_per_count", "threshold_counts",
                        "sensitivity", "tare_frames", "frame_timeout_ms", "boot_wait_s", "errors_to_reopen"});
  r.text(d, "port", c.dsa_port);
  r.integer(d, "dsa", "left_matrix", c.left_matrix, 0, 5);
  r.integer(d, "dsa", "right_matrix", c.right_matrix, 0, 5);
  if (c.left_matrix % 2 != 1 || c.right_matrix % 2 != 1 || c.left_matrix == c.right_matrix) {
    r.fail("dsa.left_matrix/right_matrix", "two different distal matrices (1, 3 or 5) expected");
  }
  r.flag(d, "mirror_columns", c.mirror_columns);
  r.number(d, "dsa", "newton_per_count", c.newton_per_count, 1e-7, 1.0);
  r.integer(d, "dsa", "threshold_counts", c.threshold_counts, 0, 4095);
  r.number(d, "dsa", "sensitivity", c.sensitivity, 0, 1);
  r.integer(d, "dsa", "tare_frames", c.tare_frames, 0, 1000);
  r.number(d, "dsa", "frame_timeout_ms", c.frame_timeout_ms, 50, 10000);
  r.number(d, "dsa", "boot_wait_s", c.boot_wait_s, 0, 60);
  r.integer(d, "dsa", "errors_to_reopen", c.errors_to_reopen, 1, 1000);
  return c;
}

Sdh2HandConfig load_sdh2_hand_config(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw ConfigError(path + ": cannot read the hand configuration");
  std::stringstream ss;
  ss << in.rdbuf();
  return parse_sdh2_hand_config(ss.str(), path);
}

}  // namespace telemanip::devices
