#include "telemanip/protocol/messages.hpp"

namespace telemanip::protocol {

const char* b_cause_name(std::uint16_t flags) {
  if (flags & kFlagCauseFrictionCone) return "friction_cone";
  if (flags & kFlagCauseReach) return "reach";
  if (flags & kFlagCauseNoContact) return "no_contact";
  return "none";
}

const char* to_string(GraspState s) {
  switch (s) {
    case GraspState::kIdle:
      return "idle";
    case GraspState::kClosing:
      return "closing";
    case GraspState::kRaisingForce:
      return "raising-force";
    case GraspState::kHolding:
      return "holding";
    case GraspState::kLost:
      return "LOST";
    case GraspState::kCount:
      break;
  }
  return "?";
}

}  // namespace telemanip::protocol
