#include "telemanip/protocol/scheme_ports.hpp"

#include <algorithm>

namespace telemanip::protocol {

void add_scheme_port_options(OptionTable& t, SchemePortParams& p) {
  t.group("scheme ports (wave, tdpa; equal at both stations)");
  t.number("--wave-b", p.wave_b_nms_per_rad, "Nm s/rad", Range::positive(),
           "wave impedance b of --controller wave (per rad of gamma); both stations must use the same");
  t.number("--port-k", p.port_k_nm_per_rad, "Nm/rad", Range::positive(),
           "spring of the remote port's coupling to the Checker (wave, tdpa) and of tdpa's local coupling");
  t.number("--wave-drift-gain", p.wave_drift_gain_per_s, "1/s", Range::at_least(0.0),
           "wave: the remote's correction of its integrated target toward the received gamma^l (Chopra et al. "
           "2006); 0 = the bare wave transform, whose target drifts from gamma^l");
}

WaveMaster wave_master(double b, double xdot, double v_received) {
  const double s = std::sqrt(2.0 * b);
  return {.force = b * xdot - s * v_received, .u = s * xdot - v_received};
}

WaveSlave wave_slave(double b, double u_received, double force) {
  return {.xdot_desired = (std::sqrt(2.0 * b) * u_received - force) / b, .v = u_received - std::sqrt(2.0 / b) * force};
}

double DelayRateGain::update(std::int64_t send_ns, std::int64_t receive_ns) {
  if (have_ && receive_ns > receive_ns_) {
    // 1 - dT/dt over the interval; a delay that shrinks (ratio > 1) needs no gain above 1.
    // In double: the send times come off the network (with --insecure, anyone's), and their
    // int64 difference could overflow; the clocks' nanoseconds are exact in a double to 2^53.
    const double ratio = (static_cast<double>(send_ns) - static_cast<double>(send_ns_)) /
                         (static_cast<double>(receive_ns) - static_cast<double>(receive_ns_));
    gain_ = std::sqrt(std::clamp(ratio, 0.0, 1.0));
    min_gain_ = std::min(min_gain_, gain_);
  }
  have_ = true;
  send_ns_ = send_ns;
  receive_ns_ = receive_ns;
  return gain_;
}

}  // namespace telemanip::protocol
