#pragma once
// One remote.csv row: each column declared once, with its unit and meaning (the CSV header,
// the row and remote_schema.json all come from visit(); see telemetry_schema.hpp). Rows are
// written once per Checker iteration (Delta_r2); the *_true_* and *_error_* columns are the
// simulator's truth (NaN on a real hand).
#include <cmath>

#include "telemanip/common/telemetry_schema.hpp"
#include "telemanip/protocol/messages.hpp"
#include "telemanip/remote/checker.hpp"
#include "telemanip/remote/remote_station.hpp"

namespace telemanip::remote {

struct RemoteRow {
  double t_s = 0.0;
  double gamma_l_rx_rad = 0.0;
  double gamma_r_rad = 0.0;
  double gamma_true_rad = 0.0;
  double gamma_steps_rad = 0.0;
  double gamma_eq15_rad = 0.0;
  bool b = false;
  double f1_n = 0.0, f2_n = 0.0, fk_n = 0.0;
  double beta1_rad = 0.0, beta2_rad = 0.0, alpha_rad = 0.0;
  double dk_mm = 0.0;
  protocol::GraspState grasp_state = protocol::GraspState::kIdle;
  bool object_dropped = false;
  double s_r = 0.0;
  double beta1_pred_rad = 0.0, beta2_pred_rad = 0.0;
  double p1x_mm = 0.0, p1y_mm = 0.0, p2x_mm = 0.0, p2y_mm = 0.0;
  double q_l1_rad = 0.0, q_l2_rad = 0.0, q_r1_rad = 0.0, q_r2_rad = 0.0;
  bool watchdog = false;
  double command_age_s = NAN;
  IkStatus ik_status = IkStatus::kOk;
  BCause b_cause = BCause::kNone;
  double f1_true_n = NAN, f2_true_n = NAN;
  double f1_error_n = NAN, f2_error_n = NAN;
  double p1_error_mm = NAN, p2_error_mm = NAN;
  double slip1_true_mm_s = NAN, slip2_true_mm_s = NAN;
  double psi1_rad = NAN, psi2_rad = NAN;
  bool slip_alarm = false;
  double slip_residual_rad = 0.0;
  double mu_hat = 0.0;

  template <class V>
  constexpr void visit(V&& v) const {
    TELEMANIP_COLUMN(v, t_s, "s", "station clock (CLOCK_MONOTONIC; virtual in the runner)");
    TELEMANIP_COLUMN(v, gamma_l_rx_rad, "rad", "newest gamma^l received from the local station");
    TELEMANIP_COLUMN(v, gamma_r_rad, "rad", "gamma^r sent back: the configured estimator (eq. 15 by default)");
    TELEMANIP_COLUMN(v, gamma_true_rad, "rad", "the object's true rotation since the grasp (simulator truth)");
    TELEMANIP_COLUMN(v, gamma_steps_rad, "rad", "sum of the commanded rotation steps s_r Delta_gamma");
    TELEMANIP_COLUMN(v, gamma_eq15_rad, "rad", "eq. (15) estimate from the measured contacts");
    TELEMANIP_COLUMN(v, b, "bool", "B: 1 = the Checker refuses the commanded motion");
    TELEMANIP_COLUMN(v, f1_n, "N", "pad 1 normal force as the tactile frame measures it");
    TELEMANIP_COLUMN(v, f2_n, "N", "pad 2 normal force as the tactile frame measures it");
    TELEMANIP_COLUMN(v, fk_n, "N", "grasp force f_k the Checker regulates (eq. 12)");
    TELEMANIP_COLUMN(v, beta1_rad, "rad", "angle between the grasp line and pad 1's normal (eq. 11)");
    TELEMANIP_COLUMN(v, beta2_rad, "rad", "angle between the grasp line and pad 2's normal (eq. 11)");
    TELEMANIP_COLUMN(v, alpha_rad, "rad", "friction cone half-angle atan(mu)");
    TELEMANIP_COLUMN(v, dk_mm, "mm", "distance between the contacts d_k");
    TELEMANIP_ENUM_COLUMN(v, grasp_state, protocol::kGraspStateNames, "grasp sequencer state");
    TELEMANIP_COLUMN(v, object_dropped, "bool", "the object fell (simulator truth)");
    TELEMANIP_COLUMN(v, s_r, "1", "eq. (10) direction s_r = -tanh(scale (gamma_r - gamma_l))");
    TELEMANIP_COLUMN(v, beta1_pred_rad, "rad", "beta_1 predicted for the step");
    TELEMANIP_COLUMN(v, beta2_pred_rad, "rad", "beta_2 predicted for the step");
    TELEMANIP_COLUMN(v, p1x_mm, "mm", "contact 1 x in the hand plane");
    TELEMANIP_COLUMN(v, p1y_mm, "mm", "contact 1 y in the hand plane");
    TELEMANIP_COLUMN(v, p2x_mm, "mm", "contact 2 x in the hand plane");
    TELEMANIP_COLUMN(v, p2y_mm, "mm", "contact 2 y in the hand plane");
    TELEMANIP_COLUMN(v, q_l1_rad, "rad", "finger 1 proximal joint");
    TELEMANIP_COLUMN(v, q_l2_rad, "rad", "finger 1 distal joint");
    TELEMANIP_COLUMN(v, q_r1_rad, "rad", "finger 2 proximal joint");
    TELEMANIP_COLUMN(v, q_r2_rad, "rad", "finger 2 distal joint");
    TELEMANIP_COLUMN(v, watchdog, "bool", "no valid command for longer than --watchdog-timeout");
    TELEMANIP_COLUMN(v, command_age_s, "s", "age of the newest command (receive clock - its send time)");
    TELEMANIP_ENUM_COLUMN(v, ik_status, kIkStatusNames, "worse IK status of the two fingers for the step");
    TELEMANIP_ENUM_COLUMN(v, b_cause, kBCauseNames, "why B = 1");
    TELEMANIP_COLUMN(v, f1_true_n, "N", "pad 1 normal force applied now (simulator truth)");
    TELEMANIP_COLUMN(v, f2_true_n, "N", "pad 2 normal force applied now (simulator truth)");
    TELEMANIP_COLUMN(v, f1_error_n, "N", "pad 1 reading - truth at the frame's instant");
    TELEMANIP_COLUMN(v, f2_error_n, "N", "pad 2 reading - truth at the frame's instant");
    TELEMANIP_COLUMN(v, p1_error_mm, "mm", "|sensed - true centre of pressure| on pad 1");
    TELEMANIP_COLUMN(v, p2_error_mm, "mm", "|sensed - true centre of pressure| on pad 2");
    TELEMANIP_COLUMN(v, slip1_true_mm_s, "mm/s",
                     "pad 1: speed of the object over the pad at the contact, in its tangent plane (simulator truth)");
    TELEMANIP_COLUMN(v, slip2_true_mm_s, "mm/s",
                     "pad 2: speed of the object over the pad at the contact, in its tangent plane (simulator truth)");
    TELEMANIP_COLUMN(v, psi1_rad, "rad", "pad 1: direction of the contact normal in the hand plane, as sensed");
    TELEMANIP_COLUMN(v, psi2_rad, "rad",
                     "pad 2: direction of the contact normal (reversed) in the hand plane, as sensed");
    TELEMANIP_COLUMN(v, slip_alarm, "bool", "the tactile slip detector saw a slip on this iteration's frame");
    TELEMANIP_COLUMN(v, slip_residual_rad, "rad",
                     "slip detector: the sensed normals' turn minus the rotation commanded, since its reference");
    TELEMANIP_COLUMN(v, mu_hat, "1", "friction coefficient the Checker's cone assumes now (--mu until a slip)");
  }
};

// remote_schema.json: RemoteRow's columns and the configured values a reader needs to judge
// them (f_d and the force band the summary counts, alpha, Delta_gamma, the periods), in the
// units their names carry, and the object's name.
SchemaContext remote_schema_context(const RemoteStation& station, const std::string& object_name);

}  // namespace telemanip::remote
