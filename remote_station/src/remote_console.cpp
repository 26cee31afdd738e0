#include "telemanip/remote/remote_console.hpp"

#include <nlohmann/json.hpp>

#include "telemanip/common/clock.hpp"
#include "telemanip/common/units.hpp"
#include "telemanip/protocol/codec.hpp"
#include "telemanip/remote/finger_kinematics.hpp"
#include "telemanip/remote/sdh2_geometry.hpp"
#include "telemanip/remote/tactile_layout.hpp"

namespace telemanip::remote {
namespace {

constexpr double kMm = 1e3;  // m -> mm

nlohmann::json point_mm(const Eigen::Vector2d& p) {
  return {p.x() * kMm, p.y() * kMm};
}

// The finger as a polyline [mm]: proximal joint, distal joint, then the pad surface from row 1
// to the tip (the part that touches the object), in the pinch plane.
nlohmann::json finger_outline(FingerSide side, const JointPair& q) {
  const auto pose = finger_pose(side, q);
  nlohmann::json chain = nlohmann::json::array({point_mm(pose.proximal_joint), point_mm(pose.distal_joint)});
  nlohmann::json pad = nlohmann::json::array();
  constexpr int kSamples = 12;
  for (int i = 0; i <= kSamples; ++i) {
    const double s = sdh2::kPadLength_m * i / kSamples;
    pad.push_back(point_mm(distal_to_world(side, q, pad_point_in_distal(s))));
  }
  const Eigen::Vector2d tip = distal_to_world(side, q, Eigen::Vector2d(0.0, sdh2::kDistalLength_m));
  chain.push_back(point_mm(tip));
  return {{"links", chain}, {"pad", pad}};
}

nlohmann::json texels(const TactileFrame& f) {
  return nlohmann::json(f.raw);
}

}  // namespace

std::string remote_console_hello(const RemoteConsoleConfig& config) {
  nlohmann::json layout = nlohmann::json::array();
  for (const auto& t : texel_layout()) layout.push_back({t.row, t.column, t.centre.s_m * kMm, t.centre.w_m * kMm});
  nlohmann::json j = {
      {"type", "hello"},
      {"side", "remote"},
      {"object", config.object},
      {"f_d_n", config.f_d_n},
      {"force_band_n", config.force_band_n},
      {"alpha_deg", config.alpha_rad * kRadToDeg},
      {"tbar_r_s", config.tbar_r_s},
      {"texel_pitch_mm", sdh2::kTexelPitch_m * kMm},
      {"texel_max_raw", kTexelMaxRaw},
      {"texels", layout},  // [row, column, s_mm, w_mm] in the order of every frame's pads
  };
  return j.dump();
}

std::string remote_console_frame(const RemoteConsoleView& v, const RemoteConsoleConfig& config,
                                 std::int64_t unix_offset_ns) {
  const auto& s = v.status;
  const auto& r = v.reading;
  const GraspGeometry g = measure_grasp(r.contact, r.q);
  nlohmann::json contacts = nlohmann::json::array();
  for (int i = 0; i < 2; ++i) {
    const auto& c = r.contact[static_cast<std::size_t>(i)];
    nlohmann::json one = {
        {"valid", c.valid}, {"force_n", c.force_n}, {"barycentre_mm", {c.at.s_m * kMm, c.at.w_m * kMm}}};
    if (g.valid) {
      const Eigen::Vector2d p = i == 0 ? g.p1 : g.p2;
      const Eigen::Vector2d n = g.normal[i];
      // The friction cone's two edges: the inward normal turned by +-alpha.
      const double a = config.alpha_rad;
      const Eigen::Vector2d e1(std::cos(a) * n.x() - std::sin(a) * n.y(), std::sin(a) * n.x() + std::cos(a) * n.y());
      const Eigen::Vector2d e2(std::cos(a) * n.x() + std::sin(a) * n.y(), -std::sin(a) * n.x() + std::cos(a) * n.y());
      one["point_mm"] = point_mm(p);
      one["normal"] = {n.x(), n.y()};
      one["cone"] = {{e1.x(), e1.y()}, {e2.x(), e2.y()}};
    }
    contacts.push_back(one);
  }
  nlohmann::json rejected = nlohmann::json::object();
  protocol::for_each_rejection(v.rx, [&](const char* reason, std::uint64_t n) { rejected[reason] = n; });
  const bool sim = !std::isnan(s.f1_true_n);
  nlohmann::json j = {
      {"type", "frame"},
      {"side", "remote"},
      {"t_s", s.t_s},
      // The same instant on the station's clock: the t_s column of its CSV rows.
      {"clock_s", ns_to_s(v.start_ns) + s.t_s},
      {"stamp_unix_ms", static_cast<double>(v.tick_ns + unix_offset_ns) * 1e-6},
      {"gamma_l_deg", s.gamma_l_rad * kRadToDeg},
      {"gamma_r_deg", s.gamma_r_rad * kRadToDeg},
      {"gamma_true_deg", sim ? nlohmann::json(s.gamma_true_rad * kRadToDeg) : nlohmann::json(nullptr)},
      {"b", s.b},
      {"b_cause", s.b ? to_string(s.b_cause) : "none"},
      {"grasp", protocol::to_string(s.grasp)},
      {"watchdog", (s.flags & protocol::kFlagCommandTimeout) != 0},
      {"hand_fault", s.hand_fault ? s.hand_fault_reason : ""},
      {"dropped", s.dropped},
      {"f_k_n", s.f_k_n},
      {"f_true_n", sim ? nlohmann::json({s.f1_true_n, s.f2_true_n}) : nlohmann::json(nullptr)},
      {"d_k_mm", s.d_k_mm},
      {"beta_deg", {s.beta1_rad * kRadToDeg, s.beta2_rad * kRadToDeg}},
      {"pads", {texels(r.frames[0]), texels(r.frames[1])}},
      {"contacts", contacts},
      {"grasp_line", g.valid ? nlohmann::json({point_mm(g.p1), point_mm(g.p2)}) : nlohmann::json(nullptr)},
      {"fingers", {finger_outline(FingerSide::kLeft, r.q[0]), finger_outline(FingerSide::kRight, r.q[1])}},
      {"commands_accepted", v.rx.accepted},
      {"rejected", rejected},
      {"safe_stops", v.safe_stops},
      {"hand_errors", v.hand_errors},
  };
  return j.dump();
}

}  // namespace telemanip::remote
