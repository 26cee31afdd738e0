#include "telemanip/remote/feedback_publisher.hpp"

#include "telemanip/remote/remote_station.hpp"

namespace telemanip::remote {

namespace {
std::uint16_t cause_flag(BCause c) {
  switch (c) {
    case BCause::kReach:
      return protocol::kFlagCauseReach;
    case BCause::kFrictionCone:
      return protocol::kFlagCauseFrictionCone;
    case BCause::kNoContact:
      return protocol::kFlagCauseNoContact;
    case BCause::kSlip:
      return protocol::kFlagCauseSlip;
    case BCause::kHandFault:
      return protocol::kFlagHandFault;
    case BCause::kNone:
      break;
  }
  return 0;
}
}  // namespace

std::uint16_t feedback_flags(const RemoteStatus& st, bool command_timed_out, bool have_command) {
  return static_cast<std::uint16_t>(
      (st.flags & protocol::kFlagSafeStop) | (command_timed_out ? protocol::kFlagCommandTimeout : 0) |
      (have_command ? 0 : protocol::kFlagNoCommandYet) |
      (st.b && st.b_direction > 0.0 ? protocol::kFlagRefusedPositive : 0) |
      (st.b && st.b_direction < 0.0 ? protocol::kFlagRefusedNegative : 0) | (st.b ? cause_flag(st.b_cause) : 0));
}

protocol::FeedbackMsg make_feedback(const RemoteStatus& st, const CheckerDiagnostics& diag, double alpha_rad,
                                    double port_value, const protocol::MessageReceiver<protocol::CommandMsg>& rx,
                                    std::int64_t now_ns) {
  protocol::FeedbackMsg fb;
  fb.gamma_r_rad = st.gamma_r_rad;
  fb.b = st.b ? 1 : 0;
  fb.grasp_state = st.grasp;
  fb.flags = st.flags;
  fb.f_k_n = diag.f_k_n;
  fb.beta1_rad = diag.beta1_rad;
  fb.beta2_rad = diag.beta2_rad;
  fb.alpha_rad = alpha_rad;
  fb.d_k_mm = diag.d_k_mm;
  fb.port_value = port_value;
  if (rx.has_message()) {
    fb.echo_sequence = rx.newest().header.sequence;
    fb.echo_send_time_ns = rx.newest().header.send_time_ns;
    fb.echo_hold_ns = now_ns - rx.newest_receive_ns();
  }
  return fb;
}

}  // namespace telemanip::remote
