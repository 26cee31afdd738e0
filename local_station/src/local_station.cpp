#include "telemanip/local/local_station.hpp"

#include <algorithm>
#include <array>
#include <cmath>

#include "telemanip/common/clock.hpp"
#include "telemanip/local/local_telemetry.hpp"
#include "telemanip/local/pd_controller.hpp"
#include "telemanip/local/pd_damping_controller.hpp"

namespace telemanip::local {

const char* to_string(LinkState s) {
  switch (s) {
    case LinkState::kWaiting:
      return "WAITING";
    case LinkState::kOk:
      return "OK";
    case LinkState::kLost:
      return "LINK_LOST";
  }
  return "?";
}

LocalStation::LocalStation(const LocalStationConfig& cfg, HapticDevice& device, protocol::LocalLink& link,
                           CsvRecorder* recorder)
    : cfg_(cfg),
      device_(device),
      link_(link),
      recorder_(recorder),
      sim_telemetry_(dynamic_cast<const SimulatedTelemetry*>(&device)),
      controller_(make_controller(cfg.controller)),
      log_schedule_(static_cast<std::int64_t>(1e9 / cfg.log_rate_hz), PeriodicTrigger::AfterStall::kReanchor),
      latch_(cfg.rearm_ramp_s, device.safety_limits().release_fade_s),
      safety_(device.safety_limits(), cfg.loop_period_s) {}

// One tick: read (feedback, link state, device), update (controller), write (device, command,
// statistics, telemetry). A latched device fault skips the controller: torque 0, the last
// gamma^l sent on with the device-fault flag (the remote holds), until the operator re-arms.
void LocalStation::step(std::int64_t now_ns, double dt_s) {
  if (start_ns_ < 0) start_ns_ = now_ns;
  ++ticks_;
  link_.service(now_ns);
  take_feedback();
  status_.link = supervise_link(now_ns);
  status_.t_s = ns_to_s(now_ns - start_ns_);

  consider_rearm(now_ns);
  double q = last_q_;
  const bool have_q = read_device(now_ns, q);
  if (!have_q || (latch_.latched() && latch_.gain(now_ns) == 0.0)) {
    device_.write(0.0);
    if (have_q) last_q_ = q;
    show_latch();
    safety_.zeroed();
    last_torque_nm_ = 0.0;
    status_.tau_device_nm = 0.0;
    status_.torque_gain = 0.0;
    send_command(now_ns, status_.gamma_l_rad, q, last_out_);
    ControllerOutput off = last_out_;  // the rows go on: the held gamma^l, no torque
    off.tau_device_nm = off.tau_l = off.tau_wall = 0.0;
    record(now_ns, q, off);
    if (events_ != nullptr) record_tick(now_ns, q, off, have_q);
    return;
  }
  last_q_ = q;
  ControllerInput in;
  in.q_l_rad = q;
  in.gamma_r_rad = status_.gamma_r_rad;
  in.b = status_.b;
  in.b_direction = (status_.remote_flags & protocol::kFlagRefusedPositive)   ? 1.0
                   : (status_.remote_flags & protocol::kFlagRefusedNegative) ? -1.0
                                                                             : 0.0;
  in.hand_fault = (status_.remote_flags & protocol::kFlagHandFault) != 0;
  in.link_ok = status_.link == LinkState::kOk;
  in.port_value = port_rx_.value;
  in.port_send_ns = port_rx_.send_ns;
  in.port_receive_ns = port_rx_.receive_ns;
  in.port_fresh = port_rx_.fresh;
  port_rx_.fresh = false;
  ControllerOutput out = controller_->step(in, dt_s);
  if (out.fault) ++controller_faults_;
  out.tau_device_nm = write_torque(now_ns, q, out.tau_device_nm);
  last_out_ = out;
  send_command(now_ns, out.gamma_l_rad, q, out);

  status_.gamma_l_rad = out.gamma_l_rad;
  status_.tau_device_nm = out.tau_device_nm;
  judge(q, dt_s, in, out);
  if (status_.b) ++b_ticks_;
  // Mean |tau^l| with and without B: how much more the operator feels at a wall.
  tau_abs_sum_[status_.b ? 1 : 0] += std::abs(out.tau_l);
  ++tau_ticks_[status_.b ? 1 : 0];
  show_latch();
  record(now_ns, q, out);
  if (events_ != nullptr) record_tick(now_ns, q, out, true);
}

void LocalStation::record_events(EventQueue& events) {
  events_ = &events;
  link_recorder_.emplace(events, kLocalCommandSent, kLocalFeedbackReceived);
  link_.observe(&*link_recorder_);
}

// One tick for the recording (no allocation: port_figures() returns the scheme's counters).
void LocalStation::record_tick(std::int64_t now_ns, double q, const ControllerOutput& out, bool device_ok) {
  const auto port = controller_->port_figures();
  TickEvent e;
  e.t_ns = now_ns;
  e.q_l_rad = q;
  e.tau_device_nm = out.tau_device_nm;
  e.torque_gain = status_.torque_gain;
  e.saturated = out.saturated;
  e.controller_fault = out.fault;
  e.device_ok = device_ok;
  e.gamma_l_rad = out.gamma_l_rad;
  e.theta_rad = out.theta_rad;
  e.theta_dot_rad_s = out.theta_dot_rad_s;
  e.tau_l = out.tau_l;
  e.tau_wall = out.tau_wall;
  e.port_value_sent = out.port_value;
  e.port_value_received = port_rx_.value;
  e.gamma_r_rx_rad = status_.gamma_r_rad;
  e.b_rx = status_.b;
  e.link_ok = status_.link == LinkState::kOk;
  e.energy_in_j = port.energy_in_j;
  e.energy_out_j = port.energy_out_j;
  e.dissipated_j = port.dissipated_j;
  e.min_gain = port.min_gain;
  events_->push(kLocalTick, e);
}

void LocalStation::trip(const char* reason, std::int64_t now_ns, bool fading) {
  if (!latch_.latched()) ++faults_latched_;  // a latched device fails every read after: one fault
  if (fading) {
    latch_.trip_fading(reason, now_ns);
  } else {
    latch_.trip_now(reason, now_ns);
  }
}

void LocalStation::show_latch() {
  status_.device_fault = latch_.latched();
  status_.device_fault_reason = latch_.latched() ? latch_.reason() : "";
}

bool LocalStation::read_device(std::int64_t now_ns, double& q) {
  double read_q = q;
  const DeviceStatus st = device_.read(read_q);
  if (st == DeviceStatus::kOk && std::isfinite(read_q)) {
    q = read_q;
    return true;
  }  // q stays the last good angle: the command carries it
  const char* why = device_.fault_reason();
  trip(why ? why : (st == DeviceStatus::kOk ? "the device read a non-finite angle" : to_string(st)), now_ns, false);
  return false;
}

// Only a deliberate act re-arms, and only a healthy device: then the torque ramps up, and a
// coupling whose forces were off for longer than the link timeout starts again from here.
void LocalStation::consider_rearm(std::int64_t now_ns) {
  if (!rearm_requested_.exchange(false, std::memory_order_relaxed) || !latch_.latched()) return;
  if (device_.rearm() != DeviceStatus::kOk) {
    ++status_.rearms_refused;
    return;
  }
  if (latch_.off_ns(now_ns) > s_to_ns(cfg_.link_timeout_s)) {
    controller_->reset();
    ++coupling_restarts_;
  }
  latch_.rearm(now_ns);
  safety_.zeroed();
  ++rearms_;
}

double LocalStation::write_torque(std::int64_t now_ns, double q, double tau_nm) {
  const double gain = latch_.gain(now_ns);
  const double tau = safety_.shape(q, tau_nm * gain);
  if (safety_.take_released() && !latch_.latched()) {
    ++releases_;
    trip("the handle was released (the joint ran free under the torque)", now_ns, true);
  }
  if (!latch_.latched()) max_torque_step_nm_ = std::max(max_torque_step_nm_, std::abs(tau - last_torque_nm_));
  last_torque_nm_ = tau;
  status_.torque_gain = gain;
  if (device_.write(tau) != DeviceStatus::kOk) {
    const char* why = device_.fault_reason();
    trip(why ? why : "the device refused the torque", now_ns, false);
    device_.write(0.0);
    safety_.zeroed();
    return 0.0;
  }
  return tau;
}

void LocalStation::send_command(std::int64_t now_ns, double gamma_l, double q, const ControllerOutput& out) {
  protocol::CommandMsg cmd;
  cmd.gamma_l_rad = gamma_l;
  cmd.q_l_rad = q;
  cmd.port_value = out.port_value;
  cmd.port = controller_->port_kind();
  cmd.flags = latch_.latched() ? protocol::kCommandFlagDeviceFault : 0;
  if (!out.fault) link_.send(cmd, now_ns);  // checkFinite before anything leaves
}

// The run's stability verdict and what the operator feels (summary figures; no allocation).
void LocalStation::judge(double q, double dt_s, const ControllerInput& in, const ControllerOutput& out) {
  interaction_.add({status_.t_s, dt_s, q, out.gamma_l_rad, status_.gamma_r_rad, out.tau_device_nm, status_.b,
                    in.link_ok, in.b_direction, b_arrival_age_s_, out.tau_wall});
  stability_.add(status_.t_s, out.gamma_l_rad, out.tau_l, out.saturated, status_.b, interaction_.operator_work_j());
  b_arrival_age_s_ = NAN;
}

// The newest feedback, if a new one came: gamma^r, B, the remote's state, the round trip.
void LocalStation::take_feedback() {
  auto& rx = link_.receiver();
  if (!rx.take_fresh()) return;
  const auto& fb = rx.newest();
  had_feedback_ = true;
  status_.gamma_r_rad = fb.gamma_r_rad;
  port_rx_ = {fb.port_value, fb.header.send_time_ns, rx.newest_receive_ns(), true};
  if (fb.b != 0 && !status_.b) {
    std::int64_t age_ns = 0;  // the send time comes off the network: no overflow
    if (checked_sub_ns(rx.newest_receive_ns(), fb.header.send_time_ns, age_ns)) b_arrival_age_s_ = ns_to_s(age_ns);
  }
  status_.b = fb.b != 0;
  status_.grasp_state = fb.grasp_state;
  status_.remote_flags = fb.flags;
  if (fb.echo_sequence == 0) return;
  // Round trip without synchronised clocks: both times are ours; subtract the remote's hold.
  const auto rtt_ns = round_trip_ns(rx.newest_receive_ns(), fb.echo_send_time_ns, fb.echo_hold_ns);
  if (!rtt_ns) {
    ++bad_echoes_;
    return;
  }
  rtt_hist_.record(*rtt_ns);
  rtt_fine_.record(*rtt_ns);
  hold_hist_.record(fb.echo_hold_ns);  // how long the remote held our command before answering
  status_.rtt_s = ns_to_s(*rtt_ns);
}

// LINK_LOST when no valid feedback for longer than the timeout (WAITING before the first).
LinkState LocalStation::supervise_link(std::int64_t now_ns) {
  LinkState link_state = LinkState::kWaiting;
  if (had_feedback_) {
    const bool fresh = now_ns - link_.receiver().newest_receive_ns() <= s_to_ns(cfg_.link_timeout_s);
    link_state = fresh ? LinkState::kOk : LinkState::kLost;
  }
  if (link_state == LinkState::kLost && status_.link != LinkState::kLost) ++link_lost_events_;
  return link_state;
}

// One local.csv row per log period, on its own grid (re-anchored only after a long stall).
void LocalStation::record(std::int64_t now_ns, double q, const ControllerOutput& out) {
  if (!recorder_ || !log_schedule_.due(now_ns)) return;
  double gamma_target = NAN, op_torque = NAN;
  if (sim_telemetry_) {
    gamma_target = sim_telemetry_->gamma_target_rad();
    op_torque = sim_telemetry_->operator_torque_nm();
  }
  push_row(*recorder_, LocalRow{.t_s = ns_to_s(now_ns),
                                .q_l_rad = q,
                                .gamma_l_rad = out.gamma_l_rad,
                                .theta_rad = out.theta_rad,
                                .tau_l = out.tau_l,
                                .tau_device_nm = out.tau_device_nm,
                                .gamma_r_rx_rad = status_.gamma_r_rad,
                                .b_rx = status_.b,
                                .link_ok = status_.link == LinkState::kOk,
                                .gamma_target_rad = gamma_target,
                                .operator_torque_nm = op_torque,
                                .rtt_s = status_.rtt_s,
                                .grasp_state_rx = status_.grasp_state,
                                .remote_flags = status_.remote_flags,
                                .controller_fault = out.fault,
                                .tau_wall = out.tau_wall});
}

// The scheme's port: what crossed it (wave, tdpa) and what the passivity controller took.
JsonObject LocalStation::port_json() const {
  const auto f = controller_->port_figures();
  JsonObject o;
  o.add("kind", static_cast<int>(controller_->port_kind()))
      .add("energy_in_j", f.energy_in_j)
      .add("energy_out_j", f.energy_out_j)
      .add("passivity_controller_dissipated_j", f.dissipated_j)
      .add("wave_min_delay_rate_gain", f.min_gain);
  return o;
}

JsonObject LocalStation::summary(const LatencyHistogram& lateness, std::uint64_t overruns, double duration_s) const {
  const auto stab = check_delay_stability(cfg_.controller.d, cfg_.controller.p, cfg_.tbar_l_s, cfg_.tbar_r_s);
  const JsonObject loop = loop_lateness_json(lateness, overruns);
  const JsonObject packets = protocol::link_packets_json(link_, "commands", "feedback");
  JsonObject rtt;
  rtt.add("samples", rtt_hist_.count())
      .add("p50_s", rtt_hist_.percentile_s(0.5))
      .add("p99_s", rtt_hist_.percentile_s(0.99))
      .add("max_s", rtt_hist_.max_s())
      .add("mean_s", rtt_hist_.mean_ns() * 1e-9)
      .add("fine_p50_us", rtt_fine_.percentile_us(0.5))
      .add("fine_p99_us", rtt_fine_.percentile_us(0.99))
      .add("remote_hold_p50_us", hold_hist_.percentile_us(0.5))
      .add("remote_hold_p99_us", hold_hist_.percentile_us(0.99));
  JsonObject cond;
  cond.add("d", cfg_.controller.d).add("required_d", stab.required_d).add("margin", stab.margin).add("holds", stab.ok);
  const auto& c = cfg_.controller;
  const auto nuno = check_nuno_condition(c.pdd_k_nm_per_rad, c.pdd_b_nms_per_rad, cfg_.tbar_l_s, cfg_.tbar_r_s);
  JsonObject nuno_json;
  nuno_json.add("k_nm_per_rad", c.pdd_k_nm_per_rad)
      .add("b_nms_per_rad", c.pdd_b_nms_per_rad)
      .add("required_b", nuno.required_b)
      .add("holds", nuno.ok);
  JsonObject o;
  o.add("station", "local")
      .add("controller", to_string(cfg_.controller.kind))
      .add("duration_s", duration_s)
      .add("loop", loop)
      .add("packets", packets)
      .add("round_trip_T_l_plus_T_r", rtt)
      .add("condition_3", cond)
      .add("nuno_condition", nuno_json)
      .add("port", port_json())
      .add("one_way_feedback_delay_fine_p50_us", link_.receiver().one_way_delay_fine().percentile_us(0.5))
      .add("one_way_feedback_delay_fine_p99_us", link_.receiver().one_way_delay_fine().percentile_us(0.99))
      .add("link_lost_events", link_lost_events_)
      .add("bad_echo_fields", bad_echoes_)
      .add("device_errors", device_errors())
      .add("controller_faults", controller_faults_)
      .add("device_faults_latched", faults_latched_)
      .add("device_rearms", rearms_)
      .add("device_rearms_refused", status_.rearms_refused)
      .add("coupling_restarts", coupling_restarts_)
      .add("handle_releases_detected", releases_)
      .add("velocity_faded_ticks", safety_.faded_ticks())
      .add("slew_limited_ticks", safety_.slew_limited_ticks())
      .add("max_torque_step_nm", max_torque_step_nm_)
      .add("station_steps", ticks_)
      .add("time_with_b_s", static_cast<double>(b_ticks_) * (ticks_ ? duration_s / static_cast<double>(ticks_) : 0.0))
      .add("tau_l_abs_mean_b1", tau_ticks_[1] ? tau_abs_sum_[1] / static_cast<double>(tau_ticks_[1]) : NAN)
      .add("tau_l_abs_mean_b0", tau_ticks_[0] ? tau_abs_sum_[0] / static_cast<double>(tau_ticks_[0]) : NAN)
      .add("wall_stiffness", cfg_.controller.wall_stiffness)
      .add("final_gamma_l_rad", status_.gamma_l_rad)
      .add("final_gamma_r_rad", status_.gamma_r_rad);
  JsonObject stability;
  stability.add("unstable", stability_.unstable())
      .add("verdict", to_string(stability_.verdict()))
      .add("flagged_at_s", stability_.first_flagged_s())
      .add("longest_free_saturation_s", stability_.longest_free_saturation_s());
  JsonObject metrics;
  interaction_.add_to(metrics);
  o.add("stability", stability).add("metrics", metrics);
  if (events_ != nullptr) o.add("recording", recording_json(*events_));
  return o;
}

}  // namespace telemanip::local
