#include "telemanip/remote/remote_options.hpp"
#include "telemanip/common/units.hpp"

#include <cmath>

#include <fmt/format.h>

#include "telemanip/common/config_error.hpp"
#include "telemanip/remote/sdh2_geometry.hpp"

namespace telemanip::remote {

void add_remote_control_options(CLI::App& app, RemoteControlOptions& o) {
  auto& c = o.station.checker;
  app.add_option("--object", o.object, "shipped object NAME (remote_station/objects) or FILE.toml")
      ->capture_default_str();
  app.add_option("--fd", c.f_d_n, "desired grasp force f_d [N]")->capture_default_str();
  app.add_option("--lambda", c.lambda_mm_per_n, "eq. (13) gain lambda [mm/N]")->capture_default_str();
  app.add_option("--dgamma-deg", o.dgamma_deg, "rotation step Delta_gamma per Checker iteration [deg]")
      ->capture_default_str();
  app.add_option("--mu", c.mu, "assumed minimum friction coefficient (alpha = atan mu)")->capture_default_str();
  app.add_option("--tanh-scale", c.tanh_scale_per_rad,
                 "eq. (10): s_r = -tanh(scale * (gamma_r - gamma_l)) [1/rad]; 57.3 = degrees")
      ->capture_default_str();
  app.add_option("--joint-margin-deg", o.joint_margin_deg, "IK joint-limit margin inside +-90 deg [deg]")
      ->capture_default_str();
  app.add_option("--estimator", o.estimator, "gamma^r sent to the operator: eq15 (paper) | steps")
      ->capture_default_str();
  app.add_option("--checker-period", o.station.checker_period_s, "Checker period Delta_r2 [s]")->capture_default_str();
  app.add_option("--channel-period", o.station.channel_period_s, "channel read / feedback period Delta_r3 [s]")
      ->capture_default_str();
  app.add_option("--feedback", o.feedback,
                 "when feedback is sent: periodic (every Delta_r3, the paper) | on-command (also at once on each "
                 "fresh command: at 1 kHz commands, 1000 feedback datagrams/s instead of 100)")
      ->capture_default_str();
  app.add_option("--watchdog-timeout", o.station.watchdog_timeout_s, "no valid command for this long -> flag [s]")
      ->capture_default_str();
  app.add_option("--servo-kp", o.hand.servo_kp_nm_per_rad, "simulated hand position servo stiffness [Nm/rad]")
      ->capture_default_str();
  app.add_option("--servo-kv", o.hand.servo_kv_nms_per_rad, "simulated hand position servo damping [Nm s/rad]")
      ->capture_default_str();
  app.add_option("--tactile-noise", o.hand.patch.noise_raw, "texel noise, standard deviation [raw units of 4095]")
      ->capture_default_str();
}

void finish_remote_control_options(RemoteControlOptions& o) {
  auto& c = o.station.checker;
  const auto positive = require_positive;
  positive("fd", c.f_d_n);
  positive("lambda", c.lambda_mm_per_n);
  positive("dgamma-deg", o.dgamma_deg);
  positive("mu", c.mu);
  positive("tanh-scale", c.tanh_scale_per_rad);
  positive("servo-kp", o.hand.servo_kp_nm_per_rad);
  positive("servo-kv", o.hand.servo_kv_nms_per_rad);
  positive("watchdog-timeout", o.station.watchdog_timeout_s);
  if (o.dgamma_deg > 5.0) throw ConfigError("--dgamma-deg must be <= 5 deg per iteration");
  if (c.f_d_n > 20.0) throw ConfigError("--fd must be <= 20 N (the texels saturate at 3 N each)");
  if (o.station.checker_period_s < 0.005 || o.station.checker_period_s > 1.0) {
    throw ConfigError("--checker-period must be in [0.005, 1] s");
  }
  if (o.station.channel_period_s < 0.001 || o.station.channel_period_s > 0.5) {
    throw ConfigError("--channel-period must be in [0.001, 0.5] s");
  }
  if (o.hand.patch.noise_raw < 0.0) throw ConfigError("--tactile-noise must be >= 0");
  if (!(o.joint_margin_deg >= 0.0 && o.joint_margin_deg <= 30.0))
    throw ConfigError("--joint-margin-deg must be in [0, 30]");
  c.joint_margin_rad = o.joint_margin_deg * kDegToRad;
  if (o.estimator == "eq15")
    o.station.estimator = EstimatorKind::kEq15;
  else if (o.estimator == "steps")
    o.station.estimator = EstimatorKind::kSteps;
  else
    throw ConfigError("--estimator must be eq15 or steps (got '" + o.estimator + "')");
  if (o.feedback == "periodic")
    o.station.feedback_on_command = false;
  else if (o.feedback == "on-command")
    o.station.feedback_on_command = true;
  else
    throw ConfigError("--feedback must be periodic or on-command (got '" + o.feedback + "')");
  c.dgamma_rad = o.dgamma_deg * kDegToRad;
  o.station.pregrasp_tilt_rad = o.hand.pregrasp_tilt_rad;
}

}  // namespace telemanip::remote
