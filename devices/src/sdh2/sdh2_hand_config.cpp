#include "telemanip/devices/sdh2/sdh2_hand_config.hpp"

#include <fstream>
#include <numbers>
#include <set>
#include <sstream>

#include "telemanip/common/config_error.hpp"
#include "telemanip/devices/io/toml_reader.hpp"

namespace telemanip::devices {

HandJoints Sdh2HandConfig::pregrasp() const {
  constexpr double k = std::numbers::pi / 180.0;
  const JointPair q{pregrasp_proximal_deg * k, pregrasp_distal_deg * k};
  return {q, q};
}

using TomlReader = io::TomlReader;

Sdh2HandConfig parse_sdh2_hand_config(const std::string& text, const std::string& source) {
  const toml::table t = io::parse_toml_sections(text, source, {"sdh2", "dsa"});
  Sdh2HandConfig c;
  TomlReader r(t, source);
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
  return parse_sdh2_hand_config(io::read_config_file(path, "hand configuration"), path);
}

}  // namespace telemanip::devices
