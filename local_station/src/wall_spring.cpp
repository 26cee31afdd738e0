#include "telemanip/local/wall_spring.hpp"

#include <limits>

namespace telemanip::local {

double WallSpring::torque(double gamma_l_rad, bool b, double gamma_r_rad, double refused_direction, bool both_ways) {
  if (!b) {
    state_ = State::kIdle;
    return 0.0;
  }
  if (both_ways) {
    if (state_ == State::kIdle) anchor_rad_ = gamma_r_rad;
    state_ = State::kEngaged;
    return stiffness_ > 0.0 ? -stiffness_ * (gamma_l_rad - anchor_rad_) : 0.0;
  }
  if (state_ == State::kIdle) {
    direction_ =
        refused_direction != 0.0 ? (refused_direction > 0.0 ? 1.0 : -1.0) : (gamma_l_rad >= gamma_r_rad ? 1.0 : -1.0);
    anchor_rad_ = gamma_r_rad;
    state_ = State::kEngaged;
  }
  if (state_ != State::kEngaged || stiffness_ <= 0.0) return 0.0;
  const double penetration = direction_ * (gamma_l_rad - anchor_rad_);
  if (penetration <= 0.0) {
    state_ = State::kReleased;  // back past the anchor: the episode's wall is done
    return 0.0;
  }
  return -stiffness_ * penetration * direction_;
}

WallPassivity check_wall_passivity(double stiffness, double fk_scale, double device_damping_nms_per_rad,
                                   double loop_period_s) {
  WallPassivity p;
  if (!(device_damping_nms_per_rad > 0.0) || !(loop_period_s > 0.0) || fk_scale == 0.0) {
    p.max_stiffness = std::numeric_limits<double>::infinity();
    return p;
  }
  // b > s^2 K T / 2  <=>  K < 2 b / (s^2 T)
  p.max_stiffness = 2.0 * device_damping_nms_per_rad / (fk_scale * fk_scale * loop_period_s);
  p.ok = stiffness < p.max_stiffness;
  return p;
}

}  // namespace telemanip::local
