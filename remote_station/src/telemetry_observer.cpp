#include "telemanip/remote/telemetry_observer.hpp"

#include <algorithm>
#include <cmath>

#include "telemanip/common/clock.hpp"
#include "telemanip/remote/remote_station.hpp"
#include "telemanip/remote/remote_telemetry.hpp"

namespace telemanip::remote {

TelemetryObserver::TelemetryObserver(double f_d_n, double force_band_n, double checker_period_s,
                                     const SimulationTruth* truth, CsvRecorder* recorder)
    : truth_(truth), recorder_(recorder), holding_stats_(f_d_n, force_band_n, checker_period_s) {}

void TelemetryObserver::holding_iteration(const std::array<ContactEstimate, 2>& sensed, const CheckerOutput& out,
                                          std::int64_t now_ns, CommandSeen command, const GammaEstimator& estimator,
                                          double last_rotation_sign, RemoteStatus& status) {
  HoldingSample s;
  s.now_ns = now_ns;
  s.f_k_n = out.diag.f_k_n;
  s.b = out.b;
  s.commanded = command.have_command;
  s.gamma_l_rad = command.have_command ? command.gamma_l_rad : 0.0;
  if (truth_) {
    compare_with_truth(sensed, status);
    s.has_truth = true;
    s.gamma_true_rad = truth_->object_angle_rad();
    s.eq15_rad = estimator.eq15_rad();
    s.steps_rad = estimator.steps_rad();
    s.grip_true_n = 0.5 * (status.f1_true_n + status.f2_true_n);
    s.pad_force_error_n = {status.f1_error_n, status.f2_error_n};
    s.contact_point_error_mm = {status.p1_error_mm, status.p2_error_mm};
  }
  holding_stats_.add(s);
  slip_stats_.sample(now_ns, truth_ ? &truth_->slip() : nullptr, last_rotation_sign);
}

// The reading against the simulator's truth, for the CSV row and the statistics.
void TelemetryObserver::compare_with_truth(const std::array<ContactEstimate, 2>& sensed, RemoteStatus& status) const {
  const auto now = truth_->pads_now();
  const auto at_frame = truth_->pads_at_last_frame();
  status.f1_true_n = now[0].normal_force_n;
  status.f2_true_n = now[1].normal_force_n;
  double* force_err[2] = {&status.f1_error_n, &status.f2_error_n};
  double* point_err[2] = {&status.p1_error_mm, &status.p2_error_mm};
  for (int i = 0; i < 2; ++i) {
    *force_err[i] = sensed[i].force_n - at_frame[i].normal_force_n;
    *point_err[i] = NAN;
    if (sensed[i].valid && at_frame[i].normal_force_n > 0.0) {
      const double ds = sensed[i].at.s_m - at_frame[i].centre_of_pressure.s_m;
      const double dw = sensed[i].at.w_m - at_frame[i].centre_of_pressure.w_m;
      *point_err[i] = std::hypot(ds, dw) * 1e3;
    }
  }
}

void TelemetryObserver::record(std::int64_t now_ns, const CheckerOutput& out, const HandJoints& q,
                               const RemoteStatus& status, const GammaEstimator& estimator,
                               const protocol::MessageReceiver<protocol::CommandMsg>& rx) {
  if (!recorder_) return;
  const auto& d = out.diag;
  std::int64_t age_ns = 0;  // the send time comes off the network: no overflow
  const double cmd_age =
      rx.has_message() && checked_sub_ns(now_ns, rx.newest().header.send_time_ns, age_ns) ? ns_to_s(age_ns) : NAN;
  const IkStatus ik = std::max(d.ik_left, d.ik_right);  // the worse of the two (statuses grow worse)
  push_row(*recorder_, RemoteRow{.t_s = ns_to_s(now_ns),
                                 .gamma_l_rx_rad = status.gamma_l_rad,
                                 .gamma_r_rad = status.gamma_r_rad,
                                 .gamma_true_rad = status.gamma_true_rad,
                                 .gamma_steps_rad = estimator.steps_rad(),
                                 .gamma_eq15_rad = estimator.eq15_rad(),
                                 .b = out.b,
                                 .f1_n = d.f1_n,
                                 .f2_n = d.f2_n,
                                 .fk_n = d.f_k_n,
                                 .beta1_rad = d.beta1_rad,
                                 .beta2_rad = d.beta2_rad,
                                 .alpha_rad = d.alpha_rad,
                                 .dk_mm = d.d_k_mm,
                                 .grasp_state = status.grasp,
                                 .object_dropped = status.dropped,
                                 .s_r = d.s_r,
                                 .beta1_pred_rad = d.beta1_pred_rad,
                                 .beta2_pred_rad = d.beta2_pred_rad,
                                 .p1x_mm = d.p1.x() * 1e3,
                                 .p1y_mm = d.p1.y() * 1e3,
                                 .p2x_mm = d.p2.x() * 1e3,
                                 .p2y_mm = d.p2.y() * 1e3,
                                 .q_l1_rad = q[0].proximal_rad,
                                 .q_l2_rad = q[0].distal_rad,
                                 .q_r1_rad = q[1].proximal_rad,
                                 .q_r2_rad = q[1].distal_rad,
                                 .watchdog = (status.flags & protocol::kFlagCommandTimeout) != 0,
                                 .command_age_s = cmd_age,
                                 .ik_status = ik,
                                 .b_cause = status.b_cause,
                                 .f1_true_n = status.f1_true_n,
                                 .f2_true_n = status.f2_true_n,
                                 .f1_error_n = status.f1_error_n,
                                 .f2_error_n = status.f2_error_n,
                                 .p1_error_mm = status.p1_error_mm,
                                 .p2_error_mm = status.p2_error_mm,
                                 .slip1_true_mm_s = truth_ ? truth_->slip().speed_mm_s()[0] : NAN,
                                 .slip2_true_mm_s = truth_ ? truth_->slip().speed_mm_s()[1] : NAN,
                                 .psi1_rad = status.psi_rad[0],
                                 .psi2_rad = status.psi_rad[1],
                                 .slip_alarm = status.slip_alarm,
                                 .slip_residual_rad = status.slip_residual_rad,
                                 .mu_hat = status.mu_hat});
}

void TelemetryObserver::add_to(JsonObject& grasp, double mu_hat) const {
  holding_stats_.add_to(grasp, truth_ != nullptr);
  slip_stats_.add_to(grasp, mu_hat, truth_ != nullptr);
}

}  // namespace telemanip::remote
