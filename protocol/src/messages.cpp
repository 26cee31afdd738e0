#include "telemanip/protocol/messages.hpp"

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

}  // namespace telemanip::protocol
