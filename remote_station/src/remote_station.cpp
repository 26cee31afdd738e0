#include "telemanip/remote/remote_station.hpp"

#include <array>
#include <cmath>

#include "telemanip/common/clock.hpp"
#include "telemanip/remote/feedback_publisher.hpp"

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
      grasp_(cfg_),
      port_(cfg.ports),
      telemetry_(cfg.checker.f_d_n, kForceBand_n, cfg.checker_period_s, truth, recorder) {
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
  record(now_ns, out, reading_.q);
}

// The driver's latched fault: B = 1 both ways and nothing moves; after its re-arm the targets
// the hand re-armed with (or, from a driver that does not say, the last setpoint) are posted
// again: their offset into the object is the grip, so the measured joints as a setpoint would
// let go. Then the Checker resumes from there.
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
  HandJoints held{};
  if (hand_.held_targets(held)) q_d_ = held;
  apply(q_d_);
  status_.b = false;
  status_.b_cause = BCause::kNone;
}

void RemoteStation::channel_tick(std::int64_t now_ns) {
  auto& rx = link_.receiver();
  if (rx.take_fresh()) {
    have_command_ = true;
    gamma_l_rad_ = rx.newest().gamma_l_rad;
    operator_device_fault_ = (rx.newest().flags & protocol::kCommandFlagDeviceFault) != 0;
    status_.operator_device_fault = operator_device_fault_;
    last_command_rx_ns_ = rx.newest_receive_ns();
    port_.take(rx.newest(), last_command_rx_ns_);
    if (events_ != nullptr)
      events_->push(kRemoteCommandTaken, CommandTakenEvent{now_ns, last_command_rx_ns_, rx.newest()});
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
  in.hand_behind = hand_.behind();
  in.operator_device_fault = operator_device_fault_;
  if (in.operator_device_fault) ++iterations_held_for_operator_;
  if (in.hand_behind) ++iterations_waiting_for_hand_;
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
    if (d.slip_alarm) telemetry_.slip_alarm(now_ns);
    telemetry_.holding_iteration(in.contact, d.out, now_ns, {have_command_, gamma_l_rad_}, grasp_.estimator(),
                                 grasp_.checker().last_rotation_sign(), status_);
  }
  tell_grasp_observer(state_before);
  last_out_ = d.out;
  publish_status(d.out, now_ns);
  record(now_ns, d.out, q);
  if (events_ != nullptr) record_iteration(in, d, state_before, frames);
}

void RemoteStation::record_events(EventQueue& events) {
  events_ = &events;
  link_recorder_.emplace(events, kRemoteFeedbackSent, kRemoteCommandReceived);
  link_.observe(&*link_recorder_);
}

// Everything decide() took and gave, for the recording and telemanip_replay (no allocation).
void RemoteStation::record_iteration(const GraspInput& in, const GraspDecision& d, GraspState before,
                                     const TactileFrame (&frames)[2]) {
  IterationEvent e;
  e.t_ns = in.now_ns;
  e.iteration = checker_iterations_;
  e.frames = {frames[0], frames[1]};
  e.q = in.q;
  e.q_d = in.q_d;
  e.frame_stamp_ns = in.frame_stamp_ns;
  e.have_command = in.have_command;
  e.command_stale = in.command_stale;
  e.operator_device_fault = in.operator_device_fault;
  e.hand_behind = in.hand_behind;
  e.actuation_lag_s = in.actuation_lag_s;
  e.grasp_before = static_cast<std::uint8_t>(before);
  e.decision = decision_fields(d, grasp_);
  e.f_d_n = cfg_.checker.f_d_n;
  e.force_band_n = kForceBand_n;
  e.gamma_true_rad = status_.gamma_true_rad;
  e.dropped = status_.dropped;
  events_->push(kRemoteIteration, e);
}

void RemoteStation::tell_grasp_observer(GraspState before) {
  if (grasp_observer_ && grasp_.state() != before) grasp_observer_->grasp_state_changed(before, grasp_.state());
}

// The run statistics of the summary, over the holding iterations.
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

JsonObject RemoteStation::summary(const LatencyHistogram& lateness, std::uint64_t overruns, double duration_s) const {
  const JsonObject loop = loop_lateness_json(lateness, overruns);
  const auto& rc = link_.receiver().counters();
  const JsonObject packets = protocol::link_packets_json(link_, "feedback", "command");
  JsonObject grasp;
  grasp.add("acquired_after_s", grasp_time_s_)
      .add("final_state", static_cast<int>(status_.grasp))
      .add("object_dropped", status_.dropped);
  telemetry_.add_to(grasp, grasp_.checker().mu_hat());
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
      .add("checker_iterations_waiting_for_hand", iterations_waiting_for_hand_)
      .add("checker_iterations_held_for_operator_device", iterations_held_for_operator_)
      .add("hand_fault_latched_at_s", fault_latched_s_)
      .add("hand_fault_cleared_at_s", fault_cleared_s_)
      .add("hand_driver", hand_.summary())
      .add("one_way_command_delay_p50_s", rc.accepted ? link_.receiver().one_way_delay().percentile_s(0.5) : NAN)
      .add("one_way_command_delay_fine_p50_us",
           rc.accepted ? link_.receiver().one_way_delay_fine().percentile_us(0.5) : NAN)
      .add("one_way_command_delay_fine_p99_us",
           rc.accepted ? link_.receiver().one_way_delay_fine().percentile_us(0.99) : NAN);
  if (events_ != nullptr) o.add("recording", recording_json(*events_));
  return o;
}

}  // namespace telemanip::remote
