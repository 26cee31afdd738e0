#pragma once
// Every field of the remote station's resolved configuration, named once: --record writes it
// into the recording's "remote_config" metadata (as JSON), and telemanip_replay reads it back,
// so a replay decides with the recorded station's own parameters unless told otherwise.
// A field added to RemoteStationConfig and not named here is not replayed: name it here too.
#include <string>

#include "telemanip/common/json_fields.hpp"
#include "telemanip/remote/remote_events.hpp"
#include "telemanip/remote/remote_station_config.hpp"

namespace telemanip::remote {

template <typename V>
void visit_fields(CheckerParams& c, V& v) {
  v.number("f_d_n", c.f_d_n, "N", "desired grasp force");
  v.number("lambda_mm_per_n", c.lambda_mm_per_n, "mm/N", "eq. (13) gain");
  v.number("dgamma_rad", c.dgamma_rad, "rad", "rotation step");
  v.number("mu", c.mu, "1", "assumed friction coefficient");
  v.number("tanh_scale_per_rad", c.tanh_scale_per_rad, "1/rad", "eq. (10) scale");
  v.number("joint_margin_rad", c.joint_margin_rad, "rad", "IK limit margin");
  v.number("beta_trend_smoothing", c.beta_trend_smoothing, "1", "beta trend EMA weight");
  v.number("beta_trend_limit", c.beta_trend_limit, "1", "beta trend clamp");
  v.number("cone_release_rad", c.cone_release_rad, "rad", "cone release");
  v.number("rotation_reserve_rad", c.rotation_reserve_rad, "rad", "reach reserve");
  v.number("sr_deadband_rad", c.sr_deadband_rad, "rad", "s_r deadband");
  v.number("release_deadband_rad", c.release_deadband_rad, "rad", "latch release");
  v.integer("release_dwell_iterations", c.release_dwell_iterations, "latch release at the near side");
  v.number("learned_cone_margin_rad", c.learned_cone_margin_rad, "rad", "learned cone margin");
  v.number("min_alpha_rad", c.min_alpha_rad, "rad", "smallest learned cone");
}

template <typename V>
void visit_fields(SlipDetectorParams& s, V& v) {
  v.number("fast_threshold_rad", s.fast_threshold_rad, "rad", "");
  v.number("window_s", s.window_s, "s", "");
  v.number("creep_threshold_rad", s.creep_threshold_rad, "rad", "");
  v.number("creep_window_s", s.creep_window_s, "s", "");
  v.number("settle_s", s.settle_s, "s", "");
  v.number("settle_threshold_rad", s.settle_threshold_rad, "rad", "");
  v.number("min_beta_rad", s.min_beta_rad, "rad", "");
  v.number("min_follow", s.min_follow, "1", "");
  v.number("prior_weight_rad2", s.prior_weight_rad2, "rad^2", "");
  v.number("prior_follow", s.prior_follow, "1", "");
}

template <typename V>
void visit_fields(protocol::SchemePortParams& p, V& v) {
  v.number("wave_b_nms_per_rad", p.wave_b_nms_per_rad, "Nm s/rad", "");
  v.number("port_k_nm_per_rad", p.port_k_nm_per_rad, "Nm/rad", "");
  v.number("wave_drift_gain_per_s", p.wave_drift_gain_per_s, "1/s", "");
}

template <typename V>
void visit_fields(RemoteStationConfig& c, V& v) {
  v.begin("checker", "");
  visit_fields(c.checker, v);
  v.end();
  v.enumeration("estimator", c.estimator, "0 eq15, 1 steps");
  v.number("checker_period_s", c.checker_period_s, "s", "");
  v.number("channel_period_s", c.channel_period_s, "s", "");
  v.boolean("feedback_on_command", c.feedback_on_command, "");
  v.number("watchdog_timeout_s", c.watchdog_timeout_s, "s", "");
  v.number("close_rate_rad_s", c.close_rate_rad_s, "rad/s", "");
  v.number("contact_force_n", c.contact_force_n, "N", "");
  v.number("settle_band_n", c.settle_band_n, "N", "");
  v.integer("settle_iterations", c.settle_iterations, "");
  v.number("contact_loss_s", c.contact_loss_s, "s", "");
  v.number("stale_frame_s", c.stale_frame_s, "s", "");
  v.begin("slip", "");
  visit_fields(c.slip, v);
  v.end();
  v.boolean("slip_response", c.slip_response, "");
  v.begin("pregrasp", "");
  visit_fields(c.pregrasp, v);
  v.end();
  v.begin("ports", "");
  visit_fields(c.ports, v);
  v.end();
  v.number("pregrasp_tilt_rad", c.pregrasp_tilt_rad, "rad", "");
}

inline std::string remote_config_json(RemoteStationConfig c) {
  JsonFields f(JsonFields::Mode::kMessage);
  visit_fields(c, f);
  return std::string(f.finish());
}

}  // namespace telemanip::remote
