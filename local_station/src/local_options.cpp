#include "telemanip/local/local_options.hpp"

#include <algorithm>
#include <cmath>

#include <fmt/format.h>

#include "telemanip/common/config_error.hpp"
#include "telemanip/local/pd_controller.hpp"
#include "telemanip/local/pd_damping_controller.hpp"

namespace telemanip::local {

void add_local_control_options(OptionTable& t, LocalControlOptions& o) {
  auto& c = o.station.controller;
  auto& st = o.station;
  t.group("control (local; the runner takes the same)");
  t.number("--rate-hz", o.rate_hz, "Hz", Range::closed(10, 20000), "control loop and command rate");
  t.choice("--controller", c.kind,
           {{"pd", ControllerKind::kPd},
            {"pd-damping", ControllerKind::kPdDamping},
            {"wave", ControllerKind::kWave},
            {"tdpa", ControllerKind::kTdpa},
            {"model", ControllerKind::kModel}},
           "teleoperation scheme: pd (the paper's P+d) | pd-damping (Lee & Spong 2006, Nuno et al. 2011) | wave "
           "(Niemeyer & Slotine 1991, Lozano et al. 2002) | tdpa (Ryu, Artigas & Preusche 2010) | model "
           "(model-mediated: the reachable range learned from B, rendered at once); README 'Controllers'");
  t.number("--k", c.k, "1/s^2", Range::positive(), "coupling gain k^l of eqs. (1)-(2)");
  t.number("--d", c.d, "1/s", Range::positive(), "damping d^l injected into theta");
  t.number("--p", c.p, "1/s^2", Range::positive(), "proportional gain p^l toward gamma^r");
  t.number("--pdd-k", c.pdd_k_nm_per_rad, "Nm/rad", Range::positive(),
           "pd-damping: spring K toward gamma^r (per rad of gamma); default k p / (k + p) of the paper's gains");
  t.number("--pdd-b", c.pdd_b_nms_per_rad, "Nm s/rad", Range::positive(),
           "pd-damping: damping B on gamma^l_dot; default twice the Nuno et al. bound at the paper's delay");
  t.number("--tbar-l", st.tbar_l_s, "s", Range::at_least(0), "bound of the local->remote delay *T^l");
  t.number("--tbar-r", st.tbar_r_s, "s", Range::at_least(0),
           "bound of the remote->local delay *T^r; feedback delayed more than this beyond the session's smallest "
           "delay is refused (too_late; not with --allow-unsafe-gains)");
  t.number("--fk-scale", c.fk_scale, "1", Range::positive(), "forward kinematics gamma^l = scale * q^l");
  t.number("--max-torque", c.max_device_torque_nm, "Nm", Range::positive(), "device torque saturation");
  t.number("--wall-stiffness", o.wall_stiffness, "Nm/rad", Range::at_least(0),
           "wall spring while B = 1, anchored once per episode where the remote froze (per rad of gamma); "
           "0 = the paper's bare coupling",
           1.0, "half the passivity bound at the loop rate, at most 12.5");
  t.number("--link-lost-damping", c.link_lost_damping_nms, "Nm s/rad", Range::at_least(0),
           "device damping while LINK_LOST");
  t.number("--link-timeout", st.link_timeout_s, "s", Range::positive(), "no valid feedback for this long -> LINK_LOST");
  t.number("--rearm-ramp", st.rearm_ramp_s, "s", Range::closed(0.05, 30),
           "after a device fault and the operator's re-arm (a key, SIGUSR1) the torque ramps up over this long");
  t.number("--log-rate-hz", st.log_rate_hz, "Hz", Range::positive(), "local.csv rows per second");
  t.text("--operator", o.operator_profile, "NAME|FILE.csv",
         "simulated operator: paper | reach | sine | steps | hold | FILE.csv (t_s,gamma_target_rad)");
  t.flag("--allow-unsafe-gains", o.allow_unsafe_gains,
         "start even if condition (3) fails or a delay can exceed its bound");
}

void validate_local_control_options(const LocalControlOptions& o) {
  const auto& c = o.station.controller;
  if (o.allow_unsafe_gains) return;
  if (c.kind == ControllerKind::kPdDamping) {
    const auto n =
        check_nuno_condition(c.pdd_k_nm_per_rad, c.pdd_b_nms_per_rad, o.station.tbar_l_s, o.station.tbar_r_s);
    if (n.ok) return;
    throw ConfigError(fmt::format(
        "the Nuno et al. condition fails: --pdd-b {} must exceed K sqrt(Tbar_l^2 + Tbar_r^2) / 2 = {} * sqrt({}^2 + "
        "{}^2) / 2 = {:.4g} (--allow-unsafe-gains to start anyway)",
        c.pdd_b_nms_per_rad, c.pdd_k_nm_per_rad, o.station.tbar_l_s, o.station.tbar_r_s, n.required_b));
  }
  if (c.kind != ControllerKind::kPd) return;
  const auto s = check_delay_stability(c.d, c.p, o.station.tbar_l_s, o.station.tbar_r_s);
  if (!s.ok) {
    throw ConfigError(
        fmt::format("condition (3) fails: d = {} must exceed (Tbar_l + Tbar_r) p / 2 = ({} + {}) * {} / 2 = {} "
                    "(--allow-unsafe-gains to start anyway)",
                    c.d, o.station.tbar_l_s, o.station.tbar_r_s, c.p, s.required_d));
  }
}

void validate_wall_passivity(LocalControlOptions& o, const HapticDevice& device, double loop_period_s) {
  auto& c = o.station.controller;
  const double damping = device.joint_damping_nms_per_rad();
  if (std::isnan(o.wall_stiffness)) {
    const double bound = check_wall_passivity(0.0, c.fk_scale, damping, loop_period_s).max_stiffness;
    c.wall_stiffness = std::min(kDefaultWallStiffness, 0.5 * bound);
    return;
  }
  c.wall_stiffness = o.wall_stiffness;
  const auto w = check_wall_passivity(c.wall_stiffness, c.fk_scale, damping, loop_period_s);
  if (w.ok || o.allow_unsafe_gains) return;
  throw ConfigError(fmt::format(
      "--wall-stiffness {} is not passive on '{}' at {} Hz: it must stay below 2 b / (fk_scale^2 T) = {:.1f} "
      "(b = {} Nm s/rad; --allow-unsafe-gains to start anyway)",
      c.wall_stiffness, device.name(), 1.0 / loop_period_s, w.max_stiffness, damping));
}

}  // namespace telemanip::local
