#pragma once
#include <string>

#include "telemanip/sim/mujoco_hand.hpp"

namespace telemanip::sim {

// Pad collision pieces are named "<L|R>" kPadGeomInfix "<column>", e.g. "L_pad0".
inline constexpr const char* kPadGeomInfix = "_pad";

// MJCF of the pinch with the object centred at (0, object_y_m, 0).
std::string make_hand_xml(const ObjectSpec& object, const MujocoHandParams& params, double object_y_m);

}  // namespace telemanip::sim
