#include "telemanip/devices/phantom/phantom_config.hpp"

#include <fstream>
#include <sstream>

#include "telemanip/common/config_error.hpp"
#include "telemanip/devices/io/toml_reader.hpp"

namespace telemanip::devices {

PhantomConfig parse_phantom_config(const std::string& text, const std::string& source) {
  const toml::table t = io::parse_toml_sections(text, source, {"base", "hold", "safety", "servo"});
  io::TomlReader r(t, source);
  PhantomConfig c;
  const auto* base = r.section("base", {"torque_limit_nm", "lever_m", "damping_nms_per_rad"});
  if (!base || !(*base)["torque_limit_nm"]) {
    throw ConfigError(source + ": base.torque_limit_nm is required (start low: README 'On a real PHANTOM')");
  }
  r.number(base, "base", "torque_limit_nm", c.torque_limit_nm, 0.001, 10.0);
  r.number(base, "base", "lever_m", c.lever_m, 0.05, 1.0);
  r.number(base, "base", "damping_nms_per_rad", c.damping_nms_per_rad, 0.0, 1.0);
  const auto* hold = r.section(
      "hold", {"joint_pose_rad", "gimbal_pose_rad", "joint_kp_nm_per_rad", "joint_kd_nms_per_rad",
               "joint_torque_limit_nm", "gimbal_kp_nm_per_rad", "gimbal_kd_nms_per_rad", "gimbal_torque_limit_nm"});
  r.numbers(hold, "hold", "joint_pose_rad", c.joint_pose_rad, -3.2, 3.2);
  r.numbers(hold, "hold", "gimbal_pose_rad", c.gimbal_pose_rad, -3.2, 3.2);
  r.number(hold, "hold", "joint_kp_nm_per_rad", c.joint_kp_nm_per_rad, 0.0, 50.0);
  r.number(hold, "hold", "joint_kd_nms_per_rad", c.joint_kd_nms_per_rad, 0.0, 5.0);
  r.number(hold, "hold", "joint_torque_limit_nm", c.joint_torque_limit_nm, 0.0, 5.0);
  r.number(hold, "hold", "gimbal_kp_nm_per_rad", c.gimbal_kp_nm_per_rad, 0.0, 5.0);
  r.number(hold, "hold", "gimbal_kd_nms_per_rad", c.gimbal_kd_nms_per_rad, 0.0, 1.0);
  r.number(hold, "hold", "gimbal_torque_limit_nm", c.gimbal_torque_limit_nm, 0.0, 1.0);
  auto& s = c.safety;
  const auto* safety = r.section(
      "safety", {"torque_rate_nm_per_s", "velocity_fade_start_rad_s", "velocity_fade_end_rad_s",
                 "release_min_torque_nm", "release_window_s", "release_ratio", "release_fade_s", "inertia_kgm2"});
  r.number(safety, "safety", "torque_rate_nm_per_s", s.torque_rate_nm_per_s, 1.0, 10000.0);
  r.number(safety, "safety", "velocity_fade_start_rad_s", s.velocity_fade_start_rad_s, 0.1, 100.0);
  r.number(safety, "safety", "velocity_fade_end_rad_s", s.velocity_fade_end_rad_s, 0.1, 100.0);
  r.number(safety, "safety", "release_min_torque_nm", s.release_min_torque_nm, 0.0, 10.0);
  r.number(safety, "safety", "release_window_s", s.release_window_s, 0.003, 0.05);
  r.number(safety, "safety", "release_ratio", s.release_ratio, 0.05, 1.0);
  r.number(safety, "safety", "release_fade_s", s.release_fade_s, 0.001, 0.045);
  r.number(safety, "safety", "inertia_kgm2", s.inertia_kgm2, 1e-5, 1.0);
  if (!(s.velocity_fade_end_rad_s > s.velocity_fade_start_rad_s)) {
    throw ConfigError(source + ": safety.velocity_fade_end_rad_s must be above velocity_fade_start_rad_s");
  }
  const auto* servo = r.section("servo", {"stall_ms"});
  r.number(servo, "servo", "stall_ms", c.stall_ms, 2.0, 100.0);
  return c;
}

PhantomConfig load_phantom_config(const std::string& path) {
  return parse_phantom_config(io::read_config_file(path, "PHANTOM configuration file"), path);
}

}  // namespace telemanip::devices
