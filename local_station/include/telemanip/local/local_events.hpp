#pragma once
// What the local station records per tick (--record): the device's angle and torque at the
// loop's rate (1 kHz), the controller's port values and energy observers, and, through the
// link, each command sent and each feedback datagram received. Pushed by the loop into an
// EventQueue; visit_fields() names the fields once for the JSON writer and its schema.
//
// Channels: /local/device, /local/controller, /local/command_sent, /local/feedback_received.
#include <cstdint>
#include <vector>

#include "telemanip/common/event_channel.hpp"
#include "telemanip/protocol/link_recorder.hpp"

namespace telemanip::local {

enum LocalEventKind : std::uint16_t {
  kLocalCommandSent = 1,
  kLocalFeedbackReceived = 2,
  kLocalTick = 3,
};

struct TickEvent {
  std::int64_t t_ns = 0;  // the loop tick [ns]
  double q_l_rad = 0.0;   // the device's angle
  double tau_device_nm = 0.0;
  double torque_gain = 1.0;  // the fault latch's fade (0: torque off)
  bool saturated = false, controller_fault = false, device_ok = true;
  double gamma_l_rad = 0.0, theta_rad = 0.0, theta_dot_rad_s = 0.0;
  double tau_l = 0.0, tau_wall = 0.0;
  double port_value_sent = 0.0, port_value_received = 0.0;
  double gamma_r_rx_rad = 0.0;
  bool b_rx = false, link_ok = false;
  double energy_in_j = 0.0, energy_out_j = 0.0, dissipated_j = 0.0, min_gain = 1.0;
};

template <typename V>
void visit_device_fields(TickEvent& e, V& v) {
  v.integer("t_ns", e.t_ns, "the loop tick [ns]");
  v.number("q_l_rad", e.q_l_rad, "rad", "the haptic device's joint angle q^l");
  v.number("tau_device_nm", e.tau_device_nm, "Nm", "torque written to the device");
  v.number("torque_gain", e.torque_gain, "1", "the fault latch's gain on the torque");
  v.boolean("saturated", e.saturated, "the torque was saturated");
  v.boolean("device_ok", e.device_ok, "the device gave an angle this tick");
}

template <typename V>
void visit_controller_fields(TickEvent& e, V& v) {
  v.integer("t_ns", e.t_ns, "the loop tick [ns]");
  v.number("gamma_l_rad", e.gamma_l_rad, "rad", "the command gamma^l");
  v.number("theta_rad", e.theta_rad, "rad", "the scheme's reference");
  v.number("theta_dot_rad_s", e.theta_dot_rad_s, "rad/s", "its rate");
  v.number("tau_l", e.tau_l, "Nm", "coupling plus the wall, in the gamma coordinate");
  v.number("tau_wall", e.tau_wall, "Nm", "the wall's part of tau_l");
  v.boolean("controller_fault", e.controller_fault, "a non-finite value appeared");
  v.number("port_value_sent", e.port_value_sent, "port unit", "the command's port value (wave u^l, energy [J])");
  v.number("port_value_received", e.port_value_received, "port unit", "the newest feedback's port value");
  v.number("gamma_r_rx_rad", e.gamma_r_rx_rad, "rad", "the newest gamma^r received");
  v.boolean("b_rx", e.b_rx, "the newest B received");
  v.boolean("link_ok", e.link_ok, "the link is up");
  v.number("energy_in_j", e.energy_in_j, "J", "energy that entered the network at this port");
  v.number("energy_out_j", e.energy_out_j, "J", "energy that left it here");
  v.number("dissipated_j", e.dissipated_j, "J", "taken by a passivity controller");
  v.number("min_gain", e.min_gain, "1", "wave: the smallest delay-rate gain applied");
}

std::vector<EventChannel> local_event_channels();

using LocalLinkRecorder = protocol::LinkRecorder<protocol::CommandMsg, protocol::FeedbackMsg>;

}  // namespace telemanip::local
