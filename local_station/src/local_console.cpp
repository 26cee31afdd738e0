#include "telemanip/local/local_console.hpp"

#include <nlohmann/json.hpp>

#include "telemanip/common/clock.hpp"
#include "telemanip/common/units.hpp"

namespace telemanip::local {

double condition3_round_trip_limit_s(const ControllerParams& c) {
  return 2.0 * c.d / c.p;
}

std::string local_console_hello(const LocalConsoleConfig& config) {
  const auto& c = config.controller;
  nlohmann::json j = {
      {"type", "hello"},
      {"side", "local"},
      {"k", c.k},
      {"d", c.d},
      {"p", c.p},
      {"fk_scale", c.fk_scale},
      {"max_torque_nm", c.max_device_torque_nm},
      {"wall_stiffness", c.wall_stiffness},
      {"tbar_l_s", config.tbar_l_s},
      {"tbar_r_s", config.tbar_r_s},
      {"round_trip_bound_s", config.tbar_l_s + config.tbar_r_s},
      {"condition3_round_trip_limit_s", condition3_round_trip_limit_s(c)},
      {"rate_hz", config.rate_hz},
  };
  return j.dump();
}

std::string local_console_frame(const LocalConsoleView& v, const LocalConsoleConfig& config,
                                std::int64_t unix_offset_ns) {
  const auto& s = v.status;
  const auto& fb = v.feedback;
  nlohmann::json rejected = nlohmann::json::object();
  protocol::for_each_rejection(v.rx, [&](const char* reason, std::uint64_t n) { rejected[reason] = n; });
  const double limit_s = condition3_round_trip_limit_s(config.controller);
  nlohmann::json j = {
      {"type", "frame"},
      {"side", "local"},
      {"t_s", s.t_s},
      // The same instant on the station's clock: the t_s column of its CSV rows.
      {"clock_s", ns_to_s(v.start_ns) + s.t_s},
      {"stamp_unix_ms", static_cast<double>(v.tick_ns + unix_offset_ns) * 1e-6},
      {"gamma_l_deg", s.gamma_l_rad * kRadToDeg},
      {"gamma_r_deg", s.gamma_r_rad * kRadToDeg},
      {"tau_nm", s.tau_device_nm},
      {"b", s.b},
      {"b_cause", protocol::b_cause_name(fb.flags)},
      {"link", to_string(s.link)},
      {"grasp", protocol::to_string(s.grasp_state)},
      {"watchdog", (s.remote_flags & protocol::kFlagCommandTimeout) != 0},
      {"hand_fault", (s.remote_flags & protocol::kFlagHandFault) != 0},
      {"device_fault", s.device_fault},
      {"device_fault_reason", s.device_fault_reason},
      {"f_k_n", fb.f_k_n},
      {"beta_deg", {fb.beta1_rad * kRadToDeg, fb.beta2_rad * kRadToDeg}},
      {"alpha_deg", fb.alpha_rad * kRadToDeg},
      {"round_trip_s", s.rtt_s},
      {"round_trip_bound_s", config.tbar_l_s + config.tbar_r_s},
      // Condition (3) holds for any round trip below 2d/p: the margin is what is left of it now.
      {"condition3_margin_s", limit_s - s.rtt_s},
      {"feedback_accepted", v.rx.accepted},
      {"rejected", rejected},
      {"link_lost_events", v.link_lost_events},
      {"controller_faults", v.controller_faults},
  };
  return j.dump();
}

}  // namespace telemanip::local
