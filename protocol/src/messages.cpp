#include "telemanip/protocol/messages.hpp"

#include "telemanip/common/clock.hpp"

namespace telemanip::protocol {

const char* b_cause_name(std::uint16_t flags) {
  if (flags & kFlagHandFault) return "hand_fault";
  if (flags & kFlagCauseFrictionCone) return "friction_cone";
  if (flags & kFlagCauseReach) return "reach";
  if (flags & kFlagCauseNoContact) return "no_contact";
  if (flags & kFlagCauseSlip) return "slip";
  return "none";
}

const char* to_string(GraspState s) {
  const auto i = static_cast<std::size_t>(s);
  return i < kGraspStateNames.size() ? kGraspStateNames[i].data() : "?";
}

std::optional<std::int64_t> round_trip_ns(std::int64_t receive_ns, std::int64_t echo_send_ns,
                                          std::int64_t echo_hold_ns) {
  std::int64_t since_send = 0, rtt = 0;
  if (echo_hold_ns < 0 || !checked_sub_ns(receive_ns, echo_send_ns, since_send) ||
      !checked_sub_ns(since_send, echo_hold_ns, rtt) || rtt < 0) {
    return std::nullopt;
  }
  return rtt;
}

}  // namespace telemanip::protocol
