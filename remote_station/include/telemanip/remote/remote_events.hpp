#pragma once
// What the remote station records per event (--record) and telemanip_replay reads back: the
// Checker iteration (its inputs: both tactile frames, the joints, the setpoint and the flags;
// its decision: B and its cause, the betas, alpha, the predicted betas, the IK status, d_k,
// f_k, the targets; the grasp state; in simulation the truth) and each command the port took.
// The records are pushed by the loop into an EventQueue; visit_fields() names their fields
// once for the JSON writer, the schema and the replay's reader.
//
// Channels: /remote/tactile, /remote/pads_image (both pads as one foxglove.RawImage),
// /remote/joints, /remote/decision, /remote/grip (f_k against f_d and its band),
// /remote/grasp_state (changes), /remote/truth (simulation only), /remote/command_taken, and the
// link's /remote/command_received and /remote/feedback_sent.
#include <array>
#include <cstdint>
#include <vector>

#include "telemanip/common/event_channel.hpp"
#include "telemanip/devices/hand.hpp"
#include "telemanip/protocol/link_recorder.hpp"
#include "telemanip/remote/grasp_controller.hpp"

namespace telemanip::remote {

enum RemoteEventKind : std::uint16_t {
  kRemoteCommandReceived = 1,
  kRemoteFeedbackSent = 2,
  kRemoteCommandTaken = 3,
  kRemoteIteration = 4,
};

struct CommandTakenEvent {
  std::int64_t t_ns = 0;        // the channel tick that took it [ns]
  std::int64_t receive_ns = 0;  // its arrival [ns]
  protocol::CommandMsg msg{};
};

// A decision, flat (the Checker's diagnostics hold Eigen vectors, which are not trivially
// copyable).
struct DecisionFields {
  bool b = false;
  std::uint8_t cause = 0;  // BCause
  double refused_direction = 0.0;
  bool moved = false;
  double applied_rotation_rad = 0.0;
  HandJoints q_d{};  // the Checker's setpoint
  bool post_targets = false;
  HandJoints targets{};
  bool acquired = false, holding_stage = false;
  bool slip_alarm = false, slip_observed = false;
  double slip_residual_rad = 0.0;
  std::array<double, 2> psi_rad{NAN, NAN};
  std::array<double, 2> p1_m{}, p2_m{};
  double f1_n = 0.0, f2_n = 0.0, f_k_n = 0.0, d_k_mm = 0.0, d_next_mm = 0.0, phi_rad = 0.0, s_r = 0.0;
  double beta1_rad = 0.0, beta2_rad = 0.0, beta1_pred_rad = 0.0, beta2_pred_rad = 0.0;
  double alpha_rad = 0.0, mu_hat = 0.0;
  std::uint8_t ik_left = 0, ik_right = 0;  // IkStatus
  bool cone_violation = false, contacts_ok = false, latched = false;
  std::uint8_t grasp_state = 0;  // after the decision (GraspState)
  double gamma_r_rad = 0.0, gamma_eq15_rad = 0.0, gamma_steps_rad = 0.0;
};
DecisionFields decision_fields(const GraspDecision& d, const GraspController& g);

struct IterationEvent {
  std::int64_t t_ns = 0;  // the Checker tick [ns]
  std::uint64_t iteration = 0;
  // Inputs, as GraspController::decide() took them (the contacts are estimated from the frames).
  std::array<devices::TactileFrame, 2> frames{};
  HandJoints q{};
  HandJoints q_d{};
  std::int64_t frame_stamp_ns = 0;
  bool have_command = false, command_stale = false, operator_device_fault = false, hand_behind = false;
  double actuation_lag_s = 0.0;
  std::uint8_t grasp_before = 0;  // GraspState
  DecisionFields decision;
  double f_d_n = 0.0, force_band_n = 0.0;  // the grip's target and the band the summaries judge it in
  // Simulation truth (NaN on a real hand).
  double gamma_true_rad = NAN;
  bool dropped = false;
};

// The inputs of an iteration as decide() takes them.
GraspInput grasp_input(const IterationEvent& e);

template <typename V>
void visit_fields(HandJoints& q, V& v) {
  v.number("left_proximal_rad", q[0].proximal_rad, "rad", "left finger, proximal joint");
  v.number("left_distal_rad", q[0].distal_rad, "rad", "left finger, distal joint");
  v.number("right_proximal_rad", q[1].proximal_rad, "rad", "right finger, proximal joint");
  v.number("right_distal_rad", q[1].distal_rad, "rad", "right finger, distal joint");
}

template <typename V>
void visit_fields(DecisionFields& d, V& v) {
  v.boolean("b", d.b, "1 = the commanded movement is not valid");
  v.integer("cause", d.cause, "0 none, 1 reach, 2 friction_cone, 3 no_contact, 4 slip, 5 hand_fault");
  v.number("refused_direction", d.refused_direction, "1", "with B = 1: sign of the refused rotation");
  v.boolean("moved", d.moved, "a new setpoint was produced");
  v.number("applied_rotation_rad", d.applied_rotation_rad, "rad", "s_r Delta_gamma commanded");
  v.begin("q_d", "the Checker's setpoint");
  visit_fields(d.q_d, v);
  v.end();
  v.boolean("post_targets", d.post_targets, "targets posted to the hand");
  v.begin("targets", "the targets posted");
  visit_fields(d.targets, v);
  v.end();
  v.boolean("acquired", d.acquired, "the grasp was acquired on this frame");
  v.boolean("holding_stage", d.holding_stage, "the hold stage ran");
  v.boolean("slip_alarm", d.slip_alarm, "the slip detector's verdict");
  v.boolean("slip_observed", d.slip_observed, "the detector looked at this frame");
  v.number("slip_residual_rad", d.slip_residual_rad, "rad", "the detector's residual");
  v.number("psi1_rad", d.psi_rad[0], "rad", "sensed contact normal direction, pad 1");
  v.number("psi2_rad", d.psi_rad[1], "rad", "sensed contact normal direction, pad 2");
  v.number("p1_x_m", d.p1_m[0], "m", "contact 1, hand plane x");
  v.number("p1_y_m", d.p1_m[1], "m", "contact 1, hand plane y");
  v.number("p2_x_m", d.p2_m[0], "m", "contact 2, hand plane x");
  v.number("p2_y_m", d.p2_m[1], "m", "contact 2, hand plane y");
  v.number("f1_n", d.f1_n, "N", "pad 1 force");
  v.number("f2_n", d.f2_n, "N", "pad 2 force");
  v.number("f_k_n", d.f_k_n, "N", "grasp force f_k");
  v.number("d_k_mm", d.d_k_mm, "mm", "distance between the contacts d_k");
  v.number("d_next_mm", d.d_next_mm, "mm", "the planned distance d_{k+1}");
  v.number("phi_rad", d.phi_rad, "rad", "grasp line direction");
  v.number("s_r", d.s_r, "1", "eq. (10) rotation sign");
  v.number("beta1_rad", d.beta1_rad, "rad", "measured beta, pad 1");
  v.number("beta2_rad", d.beta2_rad, "rad", "measured beta, pad 2");
  v.number("beta1_pred_rad", d.beta1_pred_rad, "rad", "predicted beta for the step, pad 1");
  v.number("beta2_pred_rad", d.beta2_pred_rad, "rad", "predicted beta for the step, pad 2");
  v.number("alpha_rad", d.alpha_rad, "rad", "friction cone half-angle in force");
  v.number("mu_hat", d.mu_hat, "1", "the friction coefficient the cone assumes");
  v.integer("ik_left", d.ik_left, "0 ok, 1 no_solution, 2 outside_limits");
  v.integer("ik_right", d.ik_right, "0 ok, 1 no_solution, 2 outside_limits");
  v.boolean("cone_violation", d.cone_violation, "the step would leave the cone");
  v.boolean("contacts_ok", d.contacts_ok, "both pads report a contact");
  v.boolean("latched", d.latched, "B held from an earlier refusal");
  v.integer("grasp_state", d.grasp_state, "after the decision: 0 idle, 1 closing, 2 raising_force, 3 holding, 4 lost");
  v.number("gamma_r_rad", d.gamma_r_rad, "rad", "gamma^r as the operator is told it");
  v.number("gamma_eq15_rad", d.gamma_eq15_rad, "rad", "eq. (15) estimate");
  v.number("gamma_steps_rad", d.gamma_steps_rad, "rad", "the rotation steps' estimate");
}

// The Checker's inputs apart from the frames: /remote/joints.
template <typename V>
void visit_joint_fields(IterationEvent& e, V& v) {
  v.integer("t_ns", e.t_ns, "the Checker tick [ns]");
  v.unsigned_integer("iteration", e.iteration, "Checker iteration (counts from 1)");
  v.begin("q", "measured joints");
  visit_fields(e.q, v);
  v.end();
  v.begin("q_d", "the setpoint the hand holds");
  visit_fields(e.q_d, v);
  v.end();
  v.boolean("have_command", e.have_command, "a command has arrived");
  v.boolean("command_stale", e.command_stale, "the watchdog has flagged the command");
  v.boolean("operator_device_fault", e.operator_device_fault, "the operator's device is faulted");
  v.boolean("hand_behind", e.hand_behind, "the fingers have not reached q_d yet");
  v.number("actuation_lag_s", e.actuation_lag_s, "s", "what the frame shows lags the targets");
  v.integer("grasp_before", e.grasp_before, "grasp state before the decision");
}

// Both pads' frames: /remote/tactile.
template <typename V>
void visit_tactile_fields(IterationEvent& e, V& v) {
  v.integer("t_ns", e.t_ns, "the Checker tick [ns]");
  v.unsigned_integer("iteration", e.iteration, "Checker iteration");
  v.integer("frame_stamp_ns", e.frame_stamp_ns, "when pad 1's frame was taken [ns]");
  for (int i = 0; i < 2; ++i) {
    v.begin(i == 0 ? "pad1" : "pad2", i == 0 ? "left pad" : "right pad");
    v.integer("stamp_ns", e.frames[i].stamp_ns, "when the frame was taken [ns]");
    v.unsigned_integer("sequence", e.frames[i].sequence, "frame count of this pad");
    v.integers("raw", e.frames[i].raw, "68 texels, 4095 = 3 N, row-major: rows 1-8 six wide, rows 9-13 four wide");
    v.end();
  }
}

template <typename V>
void visit_decision_fields(IterationEvent& e, V& v) {
  v.integer("t_ns", e.t_ns, "the Checker tick [ns]");
  v.unsigned_integer("iteration", e.iteration, "Checker iteration");
  visit_fields(e.decision, v);
}

template <typename V>
void visit_fields(CommandTakenEvent& e, V& v) {
  v.integer("t_ns", e.t_ns, "the channel tick that took it [ns]");
  v.integer("receive_ns", e.receive_ns, "its arrival [ns]");
  v.begin("command", "the command");
  protocol::visit_fields(e.msg, v);
  v.end();
}

// Every channel of the remote's events.
std::vector<EventChannel> remote_event_channels();

// The link's observer for --record.
using RemoteLinkRecorder = protocol::LinkRecorder<protocol::FeedbackMsg, protocol::CommandMsg>;

}  // namespace telemanip::remote
