#pragma once
// The PHANTOM's configuration file (TOML, `local_station --device phantom --phantom-config
// FILE`): the base joint's torque limit (required: no default is safe for every device), the
// pose joints 1-2 and the gimbal are held at with a local PD (the paper uses only the base
// joint), the safety limits, and the watch on the servo callback. Unknown keys and values out
// of range stop the program at start with one line.
#include <array>
#include <string>

#include "telemanip/local/haptic_device.hpp"

namespace telemanip::devices {

struct PhantomConfig {
  // [base]
  double torque_limit_nm = 0.0;       // the base joint's torque limit [Nm] (required)
  double lever_m = 0.21;              // base axis to the handle: nominal continuous force x this = the
                                      // continuous torque the limit is checked against [m]
  double damping_nms_per_rad = 2e-3;  // identified viscous damping (the wall's passivity check)
  // [hold]: joints 1-2 and the gimbal held still
  std::array<double, 2> joint_pose_rad{0.0, 0.0};
  std::array<double, 3> gimbal_pose_rad{0.0, 0.0, 0.0};
  double joint_kp_nm_per_rad = 2.0, joint_kd_nms_per_rad = 0.1, joint_torque_limit_nm = 0.4;
  double gimbal_kp_nm_per_rad = 0.05, gimbal_kd_nms_per_rad = 0.002, gimbal_torque_limit_nm = 0.05;
  // [safety] (local::TorqueSafetyLimits)
  local::TorqueSafetyLimits safety{.torque_rate_nm_per_s = 80.0,
                                   .velocity_fade_start_rad_s = 4.0,
                                   .velocity_fade_end_rad_s = 6.0,
                                   .release_min_torque_nm = 0.1,
                                   .release_window_s = 0.010,
                                   .release_ratio = 0.5,
                                   .release_fade_s = 0.020,
                                   .inertia_kgm2 = 6.0e-3};
  // [servo]
  double stall_ms = 8.0;  // no servo frame for this long: the callback stopped (main thread's watch)
};

// Throws ConfigError "FILE: section.key: why".
PhantomConfig parse_phantom_config(const std::string& text, const std::string& source);
PhantomConfig load_phantom_config(const std::string& path);

}  // namespace telemanip::devices
