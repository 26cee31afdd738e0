#include "telemanip/remote/remote_options.hpp"
#include "telemanip/common/units.hpp"

#include <cmath>

#include <fmt/format.h>

#include "telemanip/common/config_error.hpp"
#include "telemanip/remote/sdh2_geometry.hpp"

namespace telemanip::remote {

void add_remote_control_options(OptionTable& t, RemoteControlOptions& o) {
  auto& c = o.station.checker;
  auto& st = o.station;
  t.group("control (remote; the runner takes the same)");
  t.number("--fd", c.f_d_n, "N", Range::open_closed(0, 20),
           "desired grasp force f_d (the texels saturate at 3 N each)");
  t.number("--lambda", c.lambda_mm_per_n, "mm/N", Range::positive(), "eq. (13) gain lambda");
  t.number("--dgamma-deg", c.dgamma_rad, "deg", Range::open_closed(0, 5),
           "rotation step Delta_gamma per Checker iteration", kDegToRad);
  t.number("--mu", c.mu, "1", Range::positive(), "assumed minimum friction coefficient (alpha = atan mu)");
  t.number("--tanh-scale", c.tanh_scale_per_rad, "1/rad", Range::positive(),
           "eq. (10): s_r = -tanh(scale * (gamma_r - gamma_l)); 57.3 = degrees");
  t.number("--joint-margin-deg", c.joint_margin_rad, "deg", Range::closed(0, 30),
           "IK joint-limit margin inside +-90 deg", kDegToRad);
  t.choice("--estimator", st.estimator,
           {{to_string(EstimatorKind::kEq15), EstimatorKind::kEq15},
            {to_string(EstimatorKind::kSteps), EstimatorKind::kSteps}},
           "gamma^r sent to the operator: eq15 (the paper) | steps");
  t.number("--checker-period", st.checker_period_s, "s", Range::closed(0.005, 1.0), "Checker period Delta_r2");
  t.number("--channel-period", st.channel_period_s, "s", Range::closed(0.001, 0.5),
           "channel read / feedback period Delta_r3");
  t.choice("--feedback", st.feedback_on_command, {{"periodic", false}, {"on-command", true}},
           "when feedback is sent: periodic (every Delta_r3, the paper) | on-command (also at once on each fresh "
           "command: at 1 kHz commands, 1000 feedback datagrams/s instead of 100)");
  t.number("--watchdog-timeout", st.watchdog_timeout_s, "s", Range::positive(),
           "no valid command for this long -> flag");
  t.choice("--slip-response", st.slip_response, {{"on", true}, {"off", false}},
           "on: a detected slip is B = 1 (slip), teaches the cone and re-bases gamma^r | off: detect and log only");
  t.number("--slip-threshold-deg", st.slip.fast_threshold_rad, "deg", Range::open_closed(0, 10),
           "slip detector: residual change within its window that is a slip", kDegToRad);
}

}  // namespace telemanip::remote
