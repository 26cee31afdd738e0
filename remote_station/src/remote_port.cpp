#include "telemanip/remote/remote_port.hpp"

#include <algorithm>
#include <cmath>

namespace telemanip::remote {

void RemotePort::take(const protocol::CommandMsg& cmd, std::int64_t receive_ns) {
  // Another scheme, or a restarted TDPA sender (its cumulative energy can only fall if it
  // started again): the port starts again too, its energy counts with it.
  const bool restarted = kind_ == protocol::PortKind::kEnergy && cmd.port == kind_ && cmd.port_value < value_received_;
  if (cmd.port != kind_ || restarted) *this = RemotePort(params_);
  kind_ = cmd.port;
  gamma_l_rad_ = cmd.gamma_l_rad;
  if (kind_ == protocol::PortKind::kWave) gain_.update(cmd.header.send_time_ns, receive_ns);
  if (kind_ != protocol::PortKind::kPosition) value_received_ = cmd.port_value;  // u^l, or the energy so far
}

double RemotePort::target(double gamma_r_rad, double dt_s, bool commands_stale) {
  switch (kind_) {
    case protocol::PortKind::kWave:
      last_target_rad_ = wave_target(gamma_r_rad, dt_s, commands_stale);
      break;
    case protocol::PortKind::kEnergy:
      last_target_rad_ = energy_target(gamma_r_rad);
      break;
    case protocol::PortKind::kPosition:
    case protocol::PortKind::kCount:
      last_target_rad_ = gamma_l_rad_;
      break;
  }
  return last_target_rad_;
}

void RemotePort::moved(double applied_rotation_rad) {
  energy_.add_j(-last_force_ * applied_rotation_rad);  // > 0: the hand fed the network
}

double RemotePort::wave_target(double gamma_r_rad, double dt_s, bool commands_stale) {
  if (!started_) {
    x_desired_rad_ = gamma_l_rad_;  // the waves carry rates: start where the operator is
    started_ = true;
  }
  const double b = params_.wave_b_nms_per_rad, k = params_.port_k_nm_per_rad;
  const double lambda = params_.wave_drift_gain_per_s;
  const double u = commands_stale ? 0.0 : gain_.gain() * value_received_;
  // x_d_dot = (sqrt(2b) u - K (x_d - gamma^r)) / b + lambda (gamma^l - x_d), integrated
  // implicitly in x_d: at the Checker's 20 Hz an explicit step is itself unstable once
  // dt K / b > 2 (K 28, b 0.4: 3.5). No correction while the commands are stale: gamma^l is old.
  const double pull = commands_stale ? 0.0 : lambda;
  const double x_next =
      (x_desired_rad_ + dt_s / b * (std::sqrt(2.0 * b) * u + k * gamma_r_rad) + dt_s * pull * gamma_l_rad_) /
      (1.0 + dt_s * k / b + dt_s * pull);
  const double force = k * (x_next - gamma_r_rad);
  // The wave back is the transform's for the force the Checker's spring now holds; the
  // correction's share of the rate is not a wave, and its power into the slave is counted.
  const auto s = protocol::wave_slave(b, u, force);
  correction_energy_.add_j(force * pull * (gamma_l_rad_ - x_next) * dt_s);  // > 0: fed to the slave
  x_desired_rad_ = x_next;
  v_ = s.v;
  last_force_ = force;
  return x_desired_rad_;
}

double RemotePort::energy_target(double gamma_r_rad) {
  const double k = params_.port_k_nm_per_rad;
  const double step = gamma_l_rad_ - gamma_r_rad;
  const double force = k * step;
  const double budget = std::max(0.0, value_received_ - energy_.out_j());
  double allowed = step;
  if (std::abs(force * step) > budget) {
    const double max_step = std::abs(force) > 0.0 ? budget / std::abs(force) : 0.0;
    allowed = std::clamp(step, -max_step, max_step);
    ++held_short_;
  }
  last_force_ = force;
  return gamma_r_rad + allowed;
}

double RemotePort::feedback_value() const {
  switch (kind_) {
    case protocol::PortKind::kWave:
      return v_;
    case protocol::PortKind::kEnergy:
      return energy_.in_j();
    case protocol::PortKind::kPosition:
    case protocol::PortKind::kCount:
      break;
  }
  return 0.0;
}

JsonObject RemotePort::summary() const {
  JsonObject o;
  o.add("kind", static_cast<int>(kind_))
      .add("energy_in_j", energy_.in_j())
      .add("energy_out_j", energy_.out_j())
      .add("local_energy_in_received_j", kind_ == protocol::PortKind::kEnergy ? value_received_ : 0.0)
      .add("iterations_held_short", held_short_)
      .add("wave_min_delay_rate_gain", gain_.min_gain())
      .add("drift_correction_fed_j", correction_energy_.in_j())
      .add("drift_correction_took_j", correction_energy_.out_j())
      .add("final_target_minus_gamma_l_rad", last_target_rad_ - gamma_l_rad_);
  return o;
}

}  // namespace telemanip::remote
