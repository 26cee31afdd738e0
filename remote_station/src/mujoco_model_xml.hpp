#pragma once
#include <string>

#include "telemanip/remote/mujoco_hand.hpp"

namespace telemanip::remote {

// MJCF of the pinch with the object centred at (0, object_y_m, 0).
std::string make_hand_xml(const ObjectSpec& object, const MujocoHandParams& params, double object_y_m);

}  // namespace telemanip::remote
