#pragma once
// The remote half of the scheme the local runs (the command's PortKind), in front of the
// Checker: it turns the newest command into the target the Checker follows this iteration,
// and gives the value the feedback carries back.
//   position: the target is gamma^l itself (pd, pd-damping, model: the Checker is the scheme's
//             remote half, a rate-limited follower of gamma^l(t - T^l)).
//   wave:     the slave of the wave transform (Niemeyer & Slotine 1991; wave_controller.hpp):
//             u^l, scaled by the delay-rate gain f (Lozano, Chopra & Spong 2002), and the force
//             F^r = K (x^r_d - gamma^r) of a virtual spring to the Checker give the commanded
//             rate, integrated into the target x^r_d; v^r goes back. u is zero while the
//             watchdog says commands stopped. Waves carry rates, so x^r_d drifts from gamma^l
//             (the f < 1 scaling, held and lost samples, and the rates integrated while the
//             Checker refused); a position correction lambda (gamma^l(t - T^l) - x^r_d) is added
//             to the commanded rate (Chopra, Spong, Ortega & Barabanov, IEEE T-RO 22(4), 2006,
//             their slave's position feedforward; --wave-drift-gain). Its power into the slave,
//             F^r lambda e, is outside the wave channel's passivity argument: it is counted
//             (summary port.drift_correction_fed_j / _took_j). It also runs while the Checker
//             refuses: paused there, the offset came back as a step when the episode ended,
//             and more runs were flagged ringing over 10 seeds (33 of 100 against 27; issue #30).
//   energy:   TDPA's admittance-type passivity controller (Ryu, Artigas & Preusche 2010;
//             tdpa_controller.hpp): port force F^r = K (gamma^l - gamma^r); the target is held
//             short of gamma^l when the Checker's step would let out more energy than entered
//             at the local port (received in the command), and the energy that enters here goes
//             back in the feedback.
// The port's flow is the rotation the Checker applied on the port's behalf (moved()), not
// the change of the estimate gamma^r: the estimate also moves with the grip's force-only steps
// and the contacts rocking on a face, and at a wall, with F^r large, that chatter alone would
// count as energy in and out at every iteration and drain TDPA's budget until the target could
// not move back (issue #30: B = 1 with the command back inside the reach, to the end of a run).
// Pure and allocation-free; one target() and one moved() per Checker iteration (Delta_r2).
#include <cstdint>

#include "telemanip/common/json_writer.hpp"
#include "telemanip/protocol/messages.hpp"
#include "telemanip/protocol/scheme_ports.hpp"

namespace telemanip::remote {

class RemotePort {
 public:
  explicit RemotePort(const protocol::SchemePortParams& params) : params_(params) {}

  // A fresh command: its send time (the local's clock) and our receive time [ns].
  void take(const protocol::CommandMsg& cmd, std::int64_t receive_ns);
  // The Checker's target this iteration [rad] from gamma^r now; dt_s = the Checker period [s];
  // commands_stale = the watchdog fired.
  double target(double gamma_r_rad, double dt_s, bool commands_stale);
  // The rotation the Checker applied this iteration toward that target [rad of gamma].
  void moved(double applied_rotation_rad);
  // What the feedback carries: v^r (wave), the energy in at this port [J] (energy), 0 (position).
  double feedback_value() const;
  protocol::PortKind kind() const { return kind_; }
  JsonObject summary() const;

 private:
  double wave_target(double gamma_r_rad, double dt_s, bool commands_stale);
  double energy_target(double gamma_r_rad);

  protocol::SchemePortParams params_;
  protocol::PortKind kind_ = protocol::PortKind::kPosition;
  double gamma_l_rad_ = 0.0;
  double value_received_ = 0.0;   // u^l (wave) or the local's energy in [J] (energy)
  protocol::DelayRateGain gain_;  // wave
  protocol::PortEnergy energy_;   // this port's energy
  bool started_ = false;
  double x_desired_rad_ = 0.0;              // wave: the integrated target
  double v_ = 0.0;                          // wave: the wave to send back
  double last_force_ = 0.0;                 // F^r of this iteration's target [Nm]
  protocol::PortEnergy correction_energy_;  // wave: in = fed to the slave by the correction, out = taken [J]
  std::uint64_t held_short_ = 0;            // energy: iterations the target was held short
  double last_target_rad_ = 0.0;
};

}  // namespace telemanip::remote
