#pragma once
// The local half of a bilateral teleoperation scheme, one interface for every scheme the
// station can run (--controller). Each tick the station gives the device angle and the newest
// feedback (gamma^r, B, the refused direction, the scheme's port value); the controller
// returns the torque to render and what to send (gamma^l and the scheme's port value).
//
// The shell (step) is shared: gamma^l = fk_scale q^l, the joint velocity estimate, the wall
// felt while B = 1, the link-lost damping, the device saturation and the non-finite guard.
// A scheme supplies only its coupling: the torque on the gamma coordinate and its reference.
// Pure: inputs and dt in, outputs out; no allocation, no lock, no log.
#include <array>
#include <cstdint>
#include <memory>
#include <numbers>
#include <optional>
#include <string_view>

#include "telemanip/local/wall_spring.hpp"
#include "telemanip/protocol/messages.hpp"
#include "telemanip/protocol/scheme_ports.hpp"

namespace telemanip::local {

// The schemes (README "Controllers"; each one's primary source is named in its header).
enum class ControllerKind : std::uint8_t {
  kPd = 0,         // the paper's P+d, eqs. (1)-(3) (pd_controller.hpp)
  kPdDamping = 1,  // PD + damping injection, Lee & Spong 2006 / Nuno et al. 2011
  kWave = 2,       // wave variables, Niemeyer & Slotine 1991 / Lozano, Chopra & Spong 2002
  kTdpa = 3,       // time-domain passivity, Ryu, Artigas & Preusche 2010
  kModel = 4,      // model-mediated: the reachable range learned from B, rendered at once
  kCount = 5
};
inline constexpr std::array<const char*, static_cast<std::size_t>(ControllerKind::kCount)> kControllerNames = {
    "pd", "pd-damping", "wave", "tdpa", "model"};
const char* to_string(ControllerKind k);
std::optional<ControllerKind> parse_controller_kind(std::string_view name);

struct ControllerParams {
  ControllerKind kind = ControllerKind::kPd;
  double k = 15.0;        // coupling gain k^l [1/s^2 on theta; Nm/rad on tau^l]
  double d = 8.0;         // damping injected into theta d^l [1/s]
  double p = 2.0;         // proportional gain toward gamma^r p^l [1/s^2]
  double fk_scale = 0.4;  // gamma^l = fk_scale * q^l
  double max_device_torque_nm = 1.8;
  // Wall spring while B = 1 (WallSpring: anchored once per episode where the remote froze,
  // one-sided, released on retreat) [Nm/rad of gamma]. 0 = the paper's bare coupling (its
  // wall follows from eq. 2 once gamma^r freezes, 0.28 Nm/rad at the joint: barely felt).
  // 12.5 = half the sampled-spring passivity bound on the simulated PHANTOM joint.
  double wall_stiffness = 12.5;
  // Extra damping on the device joint while the link is lost [Nm s/rad of q].
  double link_lost_damping_nms = 0.05;
  // pd-damping: tau^l = -K (gamma^l - gamma^r(t - T)) - B gamma^l_dot, on the gamma coordinate.
  // K defaults to the P+d's static stiffness k p / (k + p) = 1.76 Nm/rad with the paper's
  // gains, so both schemes hold the operator with the same spring; B to twice the least value
  // of the Nuno et al. condition at the paper's bounds (0.46 K at 0.65 + 0.65 s).
  double pdd_k_nm_per_rad = 15.0 * 2.0 / (15.0 + 2.0);
  double pdd_b_nms_per_rad = 2.0 * 0.5 * std::numbers::sqrt2 * 0.65 * (15.0 * 2.0 / (15.0 + 2.0));
  // wave and tdpa: the port parameters both stations share.
  protocol::SchemePortParams ports;
};

struct ControllerInput {
  double q_l_rad = 0.0;      // device joint angle
  double gamma_r_rad = 0.0;  // newest remote orientation received (held when stale)
  bool b = false;            // newest B received
  double b_direction = 0.0;  // direction of the refused rotation (+1 / -1; 0 = not reported)
  bool hand_fault = false;   // the remote's hand is faulted: every movement is refused
  bool link_ok = true;       // false = LINK_LOST: add damping
  // The newest feedback's port value (wave v^r, or the remote's energy in [J]) and its times:
  // send on the remote clock, receive on ours [ns]; port_fresh = it arrived this tick.
  double port_value = 0.0;
  std::int64_t port_send_ns = 0;
  std::int64_t port_receive_ns = 0;
  bool port_fresh = false;
};

struct ControllerOutput {
  double gamma_l_rad = 0.0;
  double theta_rad = 0.0;        // the scheme's reference: theta of eq. (2) for pd (README "Controllers")
  double theta_dot_rad_s = 0.0;  // its rate
  double tau_l = 0.0;            // coupling plus the wall, in the gamma coordinate [Nm]
  double tau_wall = 0.0;         // the wall's part of tau_l [Nm]
  double tau_device_nm = 0.0;    // what is written to the device, after saturation
  bool saturated = false;
  bool fault = false;       // a non-finite value appeared: torque forced to 0
  double port_value = 0.0;  // what the command carries for the remote port (wave u^l, energy in [J])
};

class TeleoperationController {
 public:
  explicit TeleoperationController(const ControllerParams& params) : params_(params), wall_(params.wall_stiffness) {}
  virtual ~TeleoperationController() = default;
  TeleoperationController(const TeleoperationController&) = delete;
  TeleoperationController& operator=(const TeleoperationController&) = delete;

  // First call (and the first after a fault) starts the scheme at gamma^l. dt_s = loop period [s].
  ControllerOutput step(const ControllerInput& in, double dt_s);
  void reset() { initialised_ = false; }
  const ControllerParams& params() const { return params_; }
  ControllerKind kind() const { return params_.kind; }
  bool faulted() const { return faulted_; }
  // What the remote's port does with the commands (PortKind): a position follower by default.
  virtual protocol::PortKind port_kind() const { return protocol::PortKind::kPosition; }
  // The scheme's own figures for the summary (energies, gains); empty by default.
  struct PortFigures {
    double energy_in_j = 0.0;   // entered the network at this port
    double energy_out_j = 0.0;  // left it here
    double dissipated_j = 0.0;  // taken by a passivity controller
    double min_gain = 1.0;      // wave: the smallest delay-rate gain f applied
  };
  virtual PortFigures port_figures() const { return {}; }

 protected:
  struct Coupling {
    double tau_l = 0.0;           // [Nm on gamma]
    double reference_rad = 0.0;   // what the device is coupled to
    double reference_rate = 0.0;  // its rate [rad/s]
    double port_value = 0.0;      // what the command carries for the remote port
  };
  // The scheme's state starts at gamma^l (first tick, and after a fault).
  virtual void start(double gamma_l_rad) = 0;
  // The scheme's coupling torque this tick. gamma_l_dot: fk_scale times the filtered joint rate.
  virtual Coupling couple(const ControllerInput& in, double gamma_l_rad, double gamma_l_dot, double dt_s) = 0;
  // The wall felt for B; by default the WallSpring anchored where the remote froze.
  virtual double wall(const ControllerInput& in, double gamma_l_rad);

 private:
  ControllerParams params_;
  WallSpring wall_;
  bool initialised_ = false;
  bool faulted_ = false;
  double prev_q_ = 0.0;
  double q_dot_filtered_ = 0.0;
};

// The scheme params.kind names, built once at assembly (not on the hot path).
std::unique_ptr<TeleoperationController> make_controller(const ControllerParams& params);

}  // namespace telemanip::local
