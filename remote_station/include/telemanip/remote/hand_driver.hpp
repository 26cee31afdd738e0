#pragma once
// The hand seam as the remote station sees it: the interface itself lives in the device layer
// (telemanip/devices/hand.hpp); what only a simulator knows is in hand_simulation.hpp.
#include "telemanip/devices/hand.hpp"

namespace telemanip::remote {

using devices::HandDriver;
using devices::HandFault;
using devices::HandJoints;
using devices::HandStatus;
using devices::JointPair;
using devices::TactileFrame;

}  // namespace telemanip::remote
