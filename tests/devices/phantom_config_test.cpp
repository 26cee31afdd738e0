// The PHANTOM file: the torque limit required, unknown keys and bad ranges one line each.
#include <gtest/gtest.h>

#include "telemanip/common/config_error.hpp"
#include "telemanip/devices/phantom/phantom_config.hpp"

using telemanip::ConfigError;
using telemanip::devices::parse_phantom_config;

namespace {
std::string error_of(const std::string& text) {
  try {
    parse_phantom_config(text, "p.toml");
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}
}  // namespace

TEST(PhantomConfig, ReadsTheKeysAndKeepsTheDefaultsElsewhere) {
  const auto c = parse_phantom_config(
      "[base]\ntorque_limit_nm = 0.3\n[hold]\njoint_pose_rad = [0.1, -0.2]\n[safety]\ntorque_rate_nm_per_s = 50\n",
      "p.toml");
  EXPECT_EQ(c.torque_limit_nm, 0.3);
  EXPECT_EQ(c.joint_pose_rad[0], 0.1);
  EXPECT_EQ(c.joint_pose_rad[1], -0.2);
  EXPECT_EQ(c.safety.torque_rate_nm_per_s, 50.0);
  EXPECT_EQ(c.safety.velocity_fade_start_rad_s, 4.0);
  EXPECT_EQ(c.stall_ms, 8.0);
}

TEST(PhantomConfig, TheTorqueLimitIsRequired) {
  EXPECT_NE(error_of("[base]\nlever_m = 0.2\n").find("base.torque_limit_nm is required"), std::string::npos);
  EXPECT_NE(error_of("").find("base.torque_limit_nm is required"), std::string::npos);
}

TEST(PhantomConfig, BadFilesStopWithOneLine) {
  EXPECT_NE(error_of("[base]\ntorque_limit_nm = 0.3\ntorque = 1\n").find("base.torque: unknown key"),
            std::string::npos);
  EXPECT_NE(error_of("[base]\ntorque_limit_nm = 0.3\n[gimbal]\n").find("gimbal: unknown section"), std::string::npos);
  EXPECT_NE(error_of("[base]\ntorque_limit_nm = -1\n").find("base.torque_limit_nm"), std::string::npos);
  EXPECT_NE(error_of("[base]\ntorque_limit_nm = 0.3\n[safety]\nvelocity_fade_start_rad_s = 6\n"
                     "velocity_fade_end_rad_s = 5\n")
                .find("velocity_fade_end_rad_s"),
            std::string::npos);
  EXPECT_NE(error_of("[servo]\nstall_ms = 200\n[base]\ntorque_limit_nm = 0.3\n").find("servo.stall_ms"),
            std::string::npos);
  EXPECT_NE(error_of("[base\n").find("p.toml"), std::string::npos);
}
