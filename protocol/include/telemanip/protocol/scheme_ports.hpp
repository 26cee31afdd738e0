#pragma once
// What both halves of a two-port teleoperation scheme share: the wave transform, the gain for
// a time-varying delay, the energy a port lets in and out, and the port parameters (which must
// be equal at both stations: one option group, declared once).
//
// Coordinates: gamma [rad of object orientation], force on gamma [Nm], power [W], energy [J].
// Pure functions and small value types; nothing allocates.
#include <cmath>
#include <cstdint>

#include "telemanip/common/option_table.hpp"

namespace telemanip::protocol {

struct SchemePortParams {
  // Wave impedance b (Niemeyer & Slotine 1991) [Nm s/rad of gamma]. Default: the damping of
  // the pd-damping scheme (twice the Nuno et al. bound at the paper's 0.65 + 0.65 s), so the
  // two damped schemes are compared at the same dissipation.
  double wave_b_nms_per_rad = 0.5 * std::sqrt(2.0 * 0.65 * 0.65) * 2.0 * (15.0 * 2.0 / (15.0 + 2.0));
  // Spring of the remote port's virtual coupling to the Checker (wave: slave force
  // F^r = K (x^r_d - gamma^r); tdpa: F^r = K (gamma^l(t - T) - gamma^r)), and of the TDPA's local
  // coupling [Nm/rad of gamma]. Default: the P+d's static stiffness k p / (k + p), paper gains.
  double port_k_nm_per_rad = 15.0 * 2.0 / (15.0 + 2.0);
  // wave: gain of the slave's position correction toward the received gamma^l (Chopra, Spong,
  // Ortega & Barabanov 2006; remote_port.hpp) [1/s]; 0 = the bare transform, which drifts.
  // Only the remote uses it. 2/s, measured over 10 seeds on every shipped object against 0.5
  // and 1/s: the only one with every final |gamma^r - gamma^l| within 1 deg (0.71 worst; the
  // others left 5 deg on a sliding prism) and with the fewest runs flagged (README "Controllers").
  double wave_drift_gain_per_s = 2.0;
};
// "--wave-b", "--port-k": both stations and the runner (once).
void add_scheme_port_options(OptionTable& t, SchemePortParams& p);

// The wave transform (Niemeyer & Slotine, IEEE J. Oceanic Eng. 16(1), 1991), with
// u = (F + b xdot) / sqrt(2b) sent forward and v = (F - b xdot) / sqrt(2b) sent back.
// Master (velocity in, force out): from its rate and the received v.
struct WaveMaster {
  double force = 0.0;  // F^l, the force the network takes from the operator: the operator feels -F^l
  double u = 0.0;      // the wave to send
};
WaveMaster wave_master(double b, double xdot, double v_received);
// Slave (force in, velocity out): from the received u and the slave's force.
struct WaveSlave {
  double xdot_desired = 0.0;  // the slave's commanded rate
  double v = 0.0;             // the wave to send back
};
WaveSlave wave_slave(double b, double u_received, double force);

// Lozano, Chopra & Spong (2002): a wave that crossed a time-varying delay T(t) keeps the
// channel passive when scaled by f with f^2 <= 1 - dT/dt. For sampled, held waves
// 1 - dT/dt = d(send time) / d(receive time) between the two newest samples used, which also
// covers a receiver that uses one sample in n (the hold replays each over its receive interval).
class DelayRateGain {
 public:
  // One fresh sample: its send time (the sender's clock) and receive time (ours) [ns]. Returns f.
  double update(std::int64_t send_ns, std::int64_t receive_ns);
  double gain() const { return gain_; }
  double min_gain() const { return min_gain_; }

 private:
  bool have_ = false;
  std::int64_t send_ns_ = 0, receive_ns_ = 0;
  double gain_ = 1.0;
  double min_gain_ = 1.0;
};

// The energy through one port (Hannaford & Ryu's passivity observer, split by direction as in
// Ryu, Artigas & Preusche 2010): power > 0 enters the network, power < 0 leaves it.
class PortEnergy {
 public:
  PortEnergy() = default;
  PortEnergy(double in_j, double out_j) : in_j_(in_j), out_j_(out_j) {}
  void add(double power_in_w, double dt_s) { add_j(power_in_w * dt_s); }
  // An energy increment [J]: > 0 entered the network, < 0 left it.
  void add_j(double e_in_j) { (e_in_j > 0.0 ? in_j_ : out_j_) += std::abs(e_in_j); }
  void add_out(double e_j) { out_j_ += e_j; }
  double in_j() const { return in_j_; }
  double out_j() const { return out_j_; }

 private:
  double in_j_ = 0.0;
  double out_j_ = 0.0;
};

}  // namespace telemanip::protocol
