#include "telemanip/remote/remote_events.hpp"

#include <string>

#include "telemanip/remote/tactile_layout.hpp"

namespace telemanip::remote {

DecisionFields decision_fields(const GraspDecision& d, const GraspController& g) {
  const CheckerOutput& o = d.out;
  const CheckerDiagnostics& dg = o.diag;
  DecisionFields f;
  f.b = o.b;
  f.cause = static_cast<std::uint8_t>(o.cause);
  f.refused_direction = o.refused_direction;
  f.moved = o.moved;
  f.applied_rotation_rad = o.applied_rotation_rad;
  f.q_d = o.q_d;
  f.post_targets = d.post_targets;
  f.targets = d.targets;
  f.acquired = d.acquired;
  f.holding_stage = d.holding_stage;
  f.slip_alarm = d.slip_alarm;
  f.slip_observed = d.slip_observed;
  f.slip_residual_rad = d.slip_residual_rad;
  f.psi_rad = d.psi_rad;
  f.p1_m = {dg.p1.x(), dg.p1.y()};
  f.p2_m = {dg.p2.x(), dg.p2.y()};
  f.f1_n = dg.f1_n;
  f.f2_n = dg.f2_n;
  f.f_k_n = dg.f_k_n;
  f.d_k_mm = dg.d_k_mm;
  f.d_next_mm = dg.d_next_mm;
  f.phi_rad = dg.phi_rad;
  f.s_r = dg.s_r;
  f.beta1_rad = dg.beta1_rad;
  f.beta2_rad = dg.beta2_rad;
  f.beta1_pred_rad = dg.beta1_pred_rad;
  f.beta2_pred_rad = dg.beta2_pred_rad;
  f.alpha_rad = dg.alpha_rad;
  f.mu_hat = dg.mu_hat;
  f.ik_left = static_cast<std::uint8_t>(dg.ik_left);
  f.ik_right = static_cast<std::uint8_t>(dg.ik_right);
  f.cone_violation = dg.cone_violation;
  f.contacts_ok = dg.contacts_ok;
  f.latched = dg.latched;
  f.grasp_state = static_cast<std::uint8_t>(g.state());
  f.gamma_r_rad = g.gamma_r_rad();
  f.gamma_eq15_rad = g.estimator().eq15_rad();
  f.gamma_steps_rad = g.estimator().steps_rad();
  return f;
}

GraspInput grasp_input(const IterationEvent& e) {
  GraspInput in;
  in.contact = {estimate_contact(e.frames[0]), estimate_contact(e.frames[1])};
  in.q = e.q;
  in.q_d = e.q_d;
  in.frame_stamp_ns = e.frame_stamp_ns;
  in.now_ns = e.t_ns;
  in.have_command = e.have_command;
  in.command_stale = e.command_stale;
  in.operator_device_fault = e.operator_device_fault;
  in.actuation_lag_s = e.actuation_lag_s;
  in.hand_behind = e.hand_behind;
  return in;
}

namespace {

template <void (*Visit)(IterationEvent&, JsonFields&)>
bool iteration_view(std::span<const std::uint8_t> b, JsonFields& f) {
  auto e = event_record<IterationEvent>(b);
  Visit(e, f);
  return true;
}

void tactile(IterationEvent& e, JsonFields& f) {
  visit_tactile_fields(e, f);
}
void joints(IterationEvent& e, JsonFields& f) {
  visit_joint_fields(e, f);
}
void decision(IterationEvent& e, JsonFields& f) {
  visit_decision_fields(e, f);
}

// Only the iterations that changed the grasp state (and the first).
bool grasp_state(std::span<const std::uint8_t> b, JsonFields& f) {
  auto e = event_record<IterationEvent>(b);
  const bool schema = f.mode() == JsonFields::Mode::kSchema;
  if (!schema && e.iteration != 1 && e.grasp_before == e.decision.grasp_state) return false;
  static constexpr const char* kNames[] = {"idle", "closing", "raising_force", "holding", "lost"};
  f.integer("t_ns", e.t_ns, "the Checker tick [ns]");
  f.unsigned_integer("iteration", e.iteration, "Checker iteration");
  f.integer("state", e.decision.grasp_state, "0 idle, 1 closing, 2 raising_force, 3 holding, 4 lost");
  f.text("name", e.decision.grasp_state < 5 ? kNames[e.decision.grasp_state] : "?", "the state's name");
  f.integer("before", e.grasp_before, "the state before");
  return true;
}

bool grip(std::span<const std::uint8_t> b, JsonFields& f) {
  auto e = event_record<IterationEvent>(b);
  f.integer("t_ns", e.t_ns, "the Checker tick [ns]");
  f.number("f_k_n", e.decision.f_k_n, "N", "grasp force f_k");
  f.number("f1_n", e.decision.f1_n, "N", "pad 1 force");
  f.number("f2_n", e.decision.f2_n, "N", "pad 2 force");
  f.number("f_d_n", e.f_d_n, "N", "desired grasp force f_d");
  f.number("band_low_n", e.f_d_n - e.force_band_n, "N", "f_d minus the band");
  f.number("band_high_n", e.f_d_n + e.force_band_n, "N", "f_d plus the band");
  return true;
}

// Simulation only: a real hand's iterations have no truth.
bool truth(std::span<const std::uint8_t> b, JsonFields& f) {
  auto e = event_record<IterationEvent>(b);
  if (f.mode() == JsonFields::Mode::kMessage && !std::isfinite(e.gamma_true_rad)) return false;
  f.integer("t_ns", e.t_ns, "the Checker tick [ns]");
  f.unsigned_integer("iteration", e.iteration, "Checker iteration");
  f.number("gamma_true_rad", e.gamma_true_rad, "rad", "the object's true angle (the simulator)");
  f.number("gamma_r_error_rad", e.decision.gamma_r_rad - e.gamma_true_rad, "rad", "gamma^r minus the truth");
  f.boolean("dropped", e.dropped, "the object has left the grasp");
  return true;
}

// Both pads as one foxglove.RawImage (JSON: the pixels in base64), for an Image panel: 13 rows
// by 13 columns, pad 1 left, a dark column, pad 2 right; a four-wide row is centred; 8 bits,
// 255 = full scale (3 N on one texel).
bool pads_image(std::span<const std::uint8_t> b, JsonFields& f) {
  auto e = event_record<IterationEvent>(b);
  constexpr int kWidth = 13, kHeight = 13;
  std::array<std::uint8_t, kWidth * kHeight> px{};
  const auto& layout = texel_layout();
  for (int pad = 0; pad < 2; ++pad) {
    for (std::size_t i = 0; i < layout.size(); ++i) {
      const int width = layout[i].row < 8 ? 6 : 4;
      const int x = pad * 7 + layout[i].column + (6 - width) / 2;
      const auto raw = e.frames[static_cast<std::size_t>(pad)].raw[i];
      px[static_cast<std::size_t>(layout[i].row * kWidth + x)] = static_cast<std::uint8_t>(raw * 255u / kTexelMaxRaw);
    }
  }
  f.begin("timestamp", "the Checker tick");
  f.integer("sec", e.t_ns / 1'000'000'000, "[s]");
  f.integer("nsec", e.t_ns % 1'000'000'000, "[ns]");
  f.end();
  f.text("frame_id", "pads", "the two pads side by side");
  f.integer("width", kWidth, "[px]");
  f.integer("height", kHeight, "[px]");
  f.text("encoding", "mono8", "8-bit grey");
  f.integer("step", kWidth, "[B per row]");
  f.base64("data", px, "the pixels");
  return true;
}

bool command_taken(std::span<const std::uint8_t> b, JsonFields& f) {
  auto e = event_record<CommandTakenEvent>(b);
  visit_fields(e, f);
  return true;
}

}  // namespace

std::vector<EventChannel> remote_event_channels() {
  std::vector<EventChannel> c = RemoteLinkRecorder::channels(kRemoteFeedbackSent, kRemoteCommandReceived,
                                                             "/remote/feedback_sent", "/remote/command_received");
  c.push_back({kRemoteCommandTaken, "/remote/command_taken", "telemanip.remote.CommandTaken", command_taken});
  c.push_back({kRemoteIteration, "/remote/tactile", "telemanip.remote.Tactile", iteration_view<tactile>});
  c.push_back({kRemoteIteration, "/remote/joints", "telemanip.remote.Joints", iteration_view<joints>});
  c.push_back({kRemoteIteration, "/remote/decision", "telemanip.remote.Decision", iteration_view<decision>});
  c.push_back({kRemoteIteration, "/remote/pads_image", "foxglove.RawImage", pads_image});
  c.push_back({kRemoteIteration, "/remote/grip", "telemanip.remote.Grip", grip});
  c.push_back({kRemoteIteration, "/remote/grasp_state", "telemanip.remote.GraspState", grasp_state});
  c.push_back({kRemoteIteration, "/remote/truth", "telemanip.remote.Truth", truth});
  return c;
}

}  // namespace telemanip::remote
