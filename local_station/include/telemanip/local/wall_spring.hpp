#pragma once
// The wall the operator feels when the remote refuses a movement (B = 1): a one-sided spring
// on gamma^l, anchored ONCE per B episode at the gamma^r where the remote froze, pushing only
// when the operator is beyond the anchor in the refused direction.
//   engaged:  tau_wall = -K (gamma^l - anchor) for penetration > 0, 0 otherwise
//   released: when the operator comes back past the anchor; no force until B falls and a new
//             episode begins, so it never resists a retreat, whatever B edges arrive late.
// The refused direction comes from the remote (FeedbackFlags); without it (an older remote)
// the sign of gamma^l - gamma^r when B rose is used. A faulted hand (both_ways) refuses every
// movement: the spring then holds the operator at the anchor from either side, and releases
// only when B falls.
//
// Passivity at the loop period T (Colgate & Schenkel 1997, sampled spring + zero-order hold):
// a virtual wall of stiffness K_dev on a device with physical viscous damping b is passive if
// b > K_dev T / 2. The spring acts on gamma = s q with torque s tau, so K_dev = s^2 K. With the
// simulated PHANTOM joint (b = 2e-3 Nm s/rad, T = 1 ms, s = 0.4): K < 2 b / (s^2 T) = 25 Nm/rad
// of gamma; the default 12.5 keeps a factor of 2 (check_wall_passivity).
namespace telemanip::local {

class WallSpring {
 public:
  explicit WallSpring(double stiffness_nm_per_rad) : stiffness_(stiffness_nm_per_rad) {}

  // Torque on the gamma coordinate [Nm] for this tick. refused_direction: +1 / -1 as the
  // remote reports it, 0 when unknown.
  double torque(double gamma_l_rad, bool b, double gamma_r_rad, double refused_direction, bool both_ways = false);

  bool engaged() const { return state_ == State::kEngaged; }
  double anchor_rad() const { return anchor_rad_; }
  double stiffness() const { return stiffness_; }

 private:
  enum class State { kIdle, kEngaged, kReleased };
  double stiffness_;
  State state_ = State::kIdle;
  double anchor_rad_ = 0.0;
  double direction_ = 0.0;
};

// The sampled-spring condition above. device_damping_nms_per_rad <= 0: unknown (not checked).
struct WallPassivity {
  bool ok = true;
  double max_stiffness = 0.0;  // the largest passive K [Nm/rad of gamma] (inf when unknown)
};
WallPassivity check_wall_passivity(double stiffness, double fk_scale, double device_damping_nms_per_rad,
                                   double loop_period_s);

}  // namespace telemanip::local
