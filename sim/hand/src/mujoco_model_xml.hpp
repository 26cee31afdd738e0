#pragma once
#include <mujoco/mujoco.h>

#include <string>
#include <vector>

#include "telemanip/sim/mujoco_hand.hpp"

namespace telemanip::sim {

// Pad collision pieces are named "<L|R>" kPadGeomInfix "<column>", e.g. "L_pad0".
inline constexpr const char* kPadGeomInfix = "_pad";

// A pad column's extent: w in [w_lo, w_hi] across the pad, rows 1 to the arc length s_end.
struct PadColumnExtent {
  double w_lo_m, w_hi_m, s_end_m;
};
std::vector<PadColumnExtent> pad_column_extents();
// The ridge along each column's centre line (mujoco_model_xml.cpp says why).
inline constexpr double kColumnCrown_m = 30e-6;

// MJCF of the pinch with the object centred at (0, object_y_m, 0).
std::string make_hand_xml(const ObjectSpec& object, const MujocoHandParams& params, double object_y_m);

// The model of that MJCF (the caller frees it with mj_deleteModel). Throws ConfigError with
// MuJoCo's message if it is rejected.
mjModel* load_hand_model(const std::string& xml);

}  // namespace telemanip::sim
