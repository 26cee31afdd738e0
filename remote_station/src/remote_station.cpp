#include "telemanip/remote/remote_station.hpp"

#include <array>
#include <cmath>

#include "telemanip/common/clock.hpp"
#include "telemanip/remote/feedback_publisher.hpp"
#include "telemanip/remote/remote_telemetry.hpp"

namespace telemanip::remote {

using protocol::GraspState;

namespace {
constexpr double kForceBand_n = 1.5;         // "within f_d +- 1.5 N", the band the summaries report
constexpr std::size_t kFaultTimesKept = 64;  // reserved at construction: latching never allocates

}  // namespace

double RemoteStation::force_band_n() const {
  return kForceBand_n;
}

RemoteStation::RemoteStation(const RemoteStationConfig& cfg, HandDriver& hand, const SimulationTruth* truth,
                             GraspObserver* grasp_observer, protocol::RemoteLink& link, CsvRecorder* recorder)
    : cfg_(cfg),
      hand_(hand),
      truth_(truth),
      grasp_observer_(grasp_observer),
      link_(link),
      recorder_(recorder),
      grasp_(cfg_),
      port_(cfg.ports),
      holding_stats_(cfg.checker.f_d_n, kForceBand_n, cfg.checker_period_s) {
  q_d_ = cfg.pregrasp;
  fault_latched_s_.reserve(kFaultTimesKept);
  fault_cleared_s_.reserve(kFaultTimesKept);
}

void RemoteStation::apply(const HandJoints& q_d) {
  for (const auto& f : q_d) {
    if (!std::isfinite(f.proximal_rad) || !std::isfinite(f.distal_rad)) {
      // checkFinite before a command leaves: keep the last finite setpoint and say why.
      ++safe_stops_;
      status_.flags |= protocol::kFlagSafeStop;
      return;
    }
  }
  q_d_ = q_d;
  if (hand_.set_joint_targets(q_d_) != HandStatus::kOk) ++hand_errors_;
}

void RemoteStation::step(std::int64_t now_ns) {
  if (start_ns_ < 0) {
    start_ns_ = now_ns;
    channel_schedule_.start(now_ns);
    checker_schedule_.start(now_ns);
    apply(cfg_.pregrasp);
    const GraspState before = grasp_.state();
    grasp_.start();
    tell_grasp_observer(before);
    status_.grasp = grasp_.state();
  }
  // The socket is drained every servo tick so that a burst (or a flood) never overflows the
  // kernel's receive buffer; the Checker still uses the newest command at its own rate.
  link_.service(now_ns);
  supervise_hand(now_ns);
  const bool periodic_due = channel_schedule_.due(now_ns);
  if (periodic_due || (cfg_.feedback_on_command && link_.receiver().is_fresh())) channel_tick(now_ns);
  // While a fault is latched the driver says so every cycle: that is one fault, not errors.
  // (A fault that the driver latched since supervise_hand() above is that fault too.)
  if (hand_.cycle(now_ns) != HandStatus::kOk && !status_.hand_fault && !hand_.fault().active) ++hand_errors_;
  if (checker_schedule_.due(now_ns)) {
    if (status_.hand_fault) {
      record_held_row(now_ns, true);
    } else {
      checker_tick(now_ns);
    }
  }
}

// A slot without a decision (the hand faulted, no new or only a stale tactile frame) keeps the
// CSV's rate: the held setpoint and the last decision (B = 1 while faulted).
void RemoteStation::record_held_row(std::int64_t now_ns, bool faulted) {
  CheckerOutput out = last_out_;
  if (faulted) out.b = true;
  record(now_ns, &out, reading_.q);
}

// The driver's latched fault: B = 1 both ways and nothing moves; after its re-arm the last
// setpoint is posted again (the hand held it through the fault: its offset into the object is
// the grip, so the measured joints as a setpoint would let go), and the Checker resumes.
void RemoteStation::supervise_hand(std::int64_t now_ns) {
  const HandFault f = hand_.fault();
  if (f.active && !status_.hand_fault) {
    status_.hand_fault = true;
    status_.hand_fault_reason = f.reason;
    ++status_.hand_faults;
    status_.b = true;
    status_.b_cause = BCause::kHandFault;
    status_.b_direction = 0.0;
    status_.t_s = ns_to_s(now_ns - start_ns_);
    if (fault_latched_s_.size() < kFaultTimesKept) fault_latched_s_.push_back(ns_to_s(now_ns));
    return;
  }
  if (f.active || !status_.hand_fault) return;
  status_.hand_fault = false;
  status_.hand_fault_reason = "";
  if (fault_cleared_s_.size() < kFaultTimesKept) fault_cleared_s_.push_back(ns_to_s(now_ns));
  apply(q_d_);
  status_.b = false;
  status_.b_cause = BCause::kNone;
}

void RemoteStation::channel_tick(std::int64_t now_ns) {
  auto& rx = link_.receiver();
  if (rx.take_fresh()) {
    have_command_ = true;
    gamma_l_rad_ = rx.newest().gamma_l_rad;
    last_command_rx_ns_ = rx.newest_receive_ns();
    port_.take(rx.newest(), last_command_rx_ns_);
  }
  const bool timed_out = have_command_ && now_ns - last_command_rx_ns_ > s_to_ns(cfg_.watchdog_timeout_s);
  if (timed_out && !(status_.flags & protocol::kFlagCommandTimeout)) ++watchdog_events_;
  // The watchdog keeps the last gamma^l target and keeps regulating force: it only flags.
  status_.flags = feedback_flags(status_, timed_out, have_command_);
  const protocol::FeedbackMsg fb =
      make_feedback(status_, last_out_.diag, grasp_.checker().alpha_rad(), port_.feedback_value(), rx, now_ns);
  link_.send(fb, now_ns);
}

// One Checker iteration (Delta_r2): read the pads and joints, run the grasp stage, publish.
void RemoteStation::checker_tick(std::int64_t now_ns) {
  TactileFrame frames[2];
  HandJoints q{};
  if (hand_.read_tactile(frames[0], frames[1]) != HandStatus::kOk || hand_.read_joints(q) != HandStatus::kOk) {
    ++hand_errors_;
    return;
  }
  // One decision per tactile frame: a slot without a new frame waits for the next one, and a
  // frame older than the bound is not decided on (the contacts it shows are history).
  if (frames[0].sequence == 0 || frames[0].sequence == decided_sequence_) {
    ++frames_reused_;
    record_held_row(now_ns, false);
    return;
  }
  if (now_ns - frames[0].stamp_ns > s_to_ns(cfg_.stale_frame_s)) {
    ++status_.stale_frames;
    record_held_row(now_ns, false);
    return;
  }
  decided_sequence_ = frames[0].sequence;
  GraspInput in;
  in.contact = {estimate_contact(frames[0]), estimate_contact(frames[1])};
  in.q = q;
  in.q_d = q_d_;
  in.frame_stamp_ns = frames[0].stamp_ns;
  in.now_ns = now_ns;
  in.have_command = have_command_;
  in.command_stale = (status_.flags & protocol::kFlagCommandTimeout) != 0;
  in.actuation_lag_s = hand_.actuation_lag_s();
  reading_ = HandReading{{frames[0], frames[1]}, q, in.contact};
  ++checker_iterations_;
  const GraspState state_before = grasp_.state();
  const GraspDecision d = grasp_.decide(in, port_);
  if (d.post_targets) apply(d.targets);
  if (d.acquired) grasp_time_s_ = ns_to_s(now_ns - start_ns_);
  if (d.holding_stage) {
    status_.slip_alarm = d.slip_alarm;
    status_.psi_rad[0] = d.psi_rad[0];
    status_.psi_rad[1] = d.psi_rad[1];
    if (d.slip_observed) status_.slip_residual_rad = d.slip_residual_rad;
    if (d.slip_alarm) slip_stats_.alarm(now_ns);
    accumulate_holding(d.checker_input, d.out, now_ns);
  }
  tell_grasp_observer(state_before);
  last_out_ = d.out;
  publish_status(d.out, now_ns);
  record(now_ns, &d.out, q);
}

void RemoteStation::tell_grasp_observer(GraspState before) {
  if (grasp_observer_ && grasp_.state() != before) grasp_observer_->grasp_state_changed(before, grasp_.state());
}

// The run statistics of the summary, over the holding iterations.
void RemoteStation::accumulate_holding(const CheckerInput& in, const CheckerOutput& out, std::int64_t now_ns) {
  HoldingSample s;
  s.now_ns = now_ns;
  s.f_k_n = out.diag.f_k_n;
  s.b = out.b;
  s.commanded = have_command_;
  s.gamma_l_rad = have_command_ ? gamma_l_rad_ : 0.0;  // the operator's command, not the port's target
  if (truth_) {
    compare_with_truth(in.contact);
    s.has_truth = true;
    s.gamma_true_rad = truth_->object_angle_rad();
    s.eq15_rad = grasp_.estimator().eq15_rad();
    s.steps_rad = grasp_.estimator().steps_rad();
    s.grip_true_n = 0.5 * (status_.f1_true_n + status_.f2_true_n);
    s.pad_force_error_n = {status_.f1_error_n, status_.f2_error_n};
    s.contact_point_error_mm = {status_.p1_error_mm, status_.p2_error_mm};
  }
  holding_stats_.add(s);
  slip_stats_.sample(now_ns, truth_ ? &truth_->slip() : nullptr, grasp_.checker().last_rotation_sign());
}

void RemoteStation::publish_status(const CheckerOutput& out, std::int64_t now_ns) {
  status_.t_s = ns_to_s(now_ns - start_ns_);
  status_.grasp = grasp_.state();
  status_.gamma_l_rad = gamma_l_rad_;
  status_.gamma_r_rad = grasp_.gamma_r_rad();
  status_.b = out.b;
  status_.f_k_n = out.diag.f_k_n;
  status_.d_k_mm = out.diag.d_k_mm;
  status_.gamma_true_rad = truth_ ? truth_->object_angle_rad() : NAN;
  status_.dropped = truth_ ? truth_->object_dropped() : false;
  status_.s_r = out.diag.s_r;
  status_.gamma_steps_rad = grasp_.estimator().steps_rad();
  status_.gamma_eq15_rad = grasp_.estimator().eq15_rad();
  status_.beta1_rad = out.diag.beta1_rad;
  status_.beta2_rad = out.diag.beta2_rad;
  status_.b_cause = out.b ? out.cause : BCause::kNone;
  status_.b_direction = out.b ? out.refused_direction : 0.0;
  status_.mu_hat = out.diag.mu_hat;
}

// The reading against the simulator's truth, for the CSV row and the statistics.
void RemoteStation::compare_with_truth(const std::array<ContactEstimate, 2>& sensed) {
  const auto now = truth_->pads_now();
  const auto at_frame = truth_->pads_at_last_frame();
  status_.f1_true_n = now[0].normal_force_n;
  status_.f2_true_n = now[1].normal_force_n;
  double* force_err[2] = {&status_.f1_error_n, &status_.f2_error_n};
  double* point_err[2] = {&status_.p1_error_mm, &status_.p2_error_mm};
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

void RemoteStation::record(std::int64_t now_ns, const CheckerOutput* out, const HandJoints& q) {
  if (!recorder_) return;
  const auto& d = out->diag;
  const auto& rx = link_.receiver();
  std::int64_t age_ns = 0;  // the send time comes off the network: no overflow
  const double cmd_age =
      rx.has_message() && checked_sub_ns(now_ns, rx.newest().header.send_time_ns, age_ns) ? ns_to_s(age_ns) : NAN;
  const IkStatus ik = std::max(d.ik_left, d.ik_right);  // the worse of the two (statuses grow worse)
  push_row(*recorder_, RemoteRow{.t_s = ns_to_s(now_ns),
                                 .gamma_l_rx_rad = status_.gamma_l_rad,
                                 .gamma_r_rad = status_.gamma_r_rad,
                                 .gamma_true_rad = status_.gamma_true_rad,
                                 .gamma_steps_rad = grasp_.estimator().steps_rad(),
                                 .gamma_eq15_rad = grasp_.estimator().eq15_rad(),
                                 .b = out->b,
                                 .f1_n = d.f1_n,
                                 .f2_n = d.f2_n,
                                 .fk_n = d.f_k_n,
                                 .beta1_rad = d.beta1_rad,
                                 .beta2_rad = d.beta2_rad,
                                 .alpha_rad = d.alpha_rad,
                                 .dk_mm = d.d_k_mm,
                                 .grasp_state = status_.grasp,
                                 .object_dropped = status_.dropped,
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
                                 .watchdog = (status_.flags & protocol::kFlagCommandTimeout) != 0,
                                 .command_age_s = cmd_age,
                                 .ik_status = ik,
                                 .b_cause = status_.b_cause,
                                 .f1_true_n = status_.f1_true_n,
                                 .f2_true_n = status_.f2_true_n,
                                 .f1_error_n = status_.f1_error_n,
                                 .f2_error_n = status_.f2_error_n,
                                 .p1_error_mm = status_.p1_error_mm,
                                 .p2_error_mm = status_.p2_error_mm,
                                 .slip1_true_mm_s = truth_ ? truth_->slip().speed_mm_s()[0] : NAN,
                                 .slip2_true_mm_s = truth_ ? truth_->slip().speed_mm_s()[1] : NAN,
                                 .psi1_rad = status_.psi_rad[0],
                                 .psi2_rad = status_.psi_rad[1],
                                 .slip_alarm = status_.slip_alarm,
                                 .slip_residual_rad = status_.slip_residual_rad,
                                 .mu_hat = status_.mu_hat});
}

JsonObject RemoteStation::summary(const LatencyHistogram& lateness, std::uint64_t overruns, double duration_s) const {
  const JsonObject loop = loop_lateness_json(lateness, overruns);
  const auto& rc = link_.receiver().counters();
  const JsonObject packets = protocol::link_packets_json(link_, "feedback", "command");
  JsonObject grasp;
  grasp.add("acquired_after_s", grasp_time_s_)
      .add("final_state", static_cast<int>(status_.grasp))
      .add("object_dropped", status_.dropped);
  holding_stats_.add_to(grasp, truth_ != nullptr);
  slip_stats_.add_to(grasp, grasp_.checker().mu_hat(), truth_ != nullptr);
  JsonObject o;
  o.add("station", "remote")
      .add("duration_s", duration_s)
      .add("hand", hand_.name())
      .add("estimator", to_string(cfg_.estimator))
      .add("loop", loop)
      .add("packets", packets)
      .add("grasp", grasp)
      .add("port", port_.summary())
      .add("checker_iterations", checker_iterations_)
      .add("watchdog_events", watchdog_events_)
      .add("safe_stops", safe_stops_)
      .add("hand_errors", hand_errors_)
      .add("hand_faults", status_.hand_faults)
      .add("tactile_frames_stale", status_.stale_frames)
      .add("checker_slots_without_new_frame", frames_reused_)
      .add("hand_fault_latched_at_s", fault_latched_s_)
      .add("hand_fault_cleared_at_s", fault_cleared_s_)
      .add("hand_driver", hand_.summary())
      .add("one_way_command_delay_p50_s", rc.accepted ? link_.receiver().one_way_delay().percentile_s(0.5) : NAN)
      .add("one_way_command_delay_fine_p50_us",
           rc.accepted ? link_.receiver().one_way_delay_fine().percentile_us(0.5) : NAN)
      .add("one_way_command_delay_fine_p99_us",
           rc.accepted ? link_.receiver().one_way_delay_fine().percentile_us(0.99) : NAN);
  return o;
}

}  // namespace telemanip::remote
