#pragma once
// The fields of the data messages, named once for every place that writes or reads them as
// JSON (--record's channels, telemanip_replay): visit_fields(msg, v) calls v.number(),
// v.integer(), v.enumeration() and v.begin()/end() on each field with its unit and meaning.
// A writer (JsonFields) takes the values, a reader assigns them.
#include "telemanip/protocol/messages.hpp"

namespace telemanip::protocol {

template <typename V>
void visit_fields(Header& h, V& v) {
  v.unsigned_integer("session_id", h.session_id, "the sender's session");
  v.unsigned_integer("sequence", h.sequence, "strictly increasing per session");
  v.integer("send_time_ns", h.send_time_ns, "the sender's clock when sealed [ns]");
}

template <typename V>
void visit_fields(CommandMsg& m, V& v) {
  v.begin("header", "");
  visit_fields(m.header, v);
  v.end();
  v.number("gamma_l_rad", m.gamma_l_rad, "rad", "commanded object orientation gamma^l");
  v.number("q_l_rad", m.q_l_rad, "rad", "haptic joint angle q^l");
  v.number("port_value", m.port_value, "port unit", "the scheme's port variable (wave u^l, energy in [J])");
  v.enumeration("port", m.port, "0 = position, 1 = wave, 2 = energy");
  v.integer("flags", m.flags, "1 = the operator's device is faulted");
}

template <typename V>
void visit_fields(FeedbackMsg& m, V& v) {
  v.begin("header", "");
  visit_fields(m.header, v);
  v.end();
  v.number("gamma_r_rad", m.gamma_r_rad, "rad", "estimated object orientation gamma^r");
  v.integer("b", m.b, "1 = the commanded movement is not valid");
  v.enumeration("grasp_state", m.grasp_state, "0 idle, 1 closing, 2 raising_force, 3 holding, 4 lost");
  v.integer("flags", m.flags, "FeedbackFlags (docs/PROTOCOL.md)");
  v.number("f_k_n", m.f_k_n, "N", "mean grasp force of both pads");
  v.number("beta1_rad", m.beta1_rad, "rad", "grasp line to pad normal, finger 1");
  v.number("beta2_rad", m.beta2_rad, "rad", "grasp line to pad normal, finger 2");
  v.number("alpha_rad", m.alpha_rad, "rad", "friction cone half-angle");
  v.number("d_k_mm", m.d_k_mm, "mm", "distance between the contact points");
  v.unsigned_integer("echo_sequence", m.echo_sequence, "the newest command held (0: none yet)");
  v.integer("echo_send_time_ns", m.echo_send_time_ns, "that command's send time, the local's clock [ns]");
  v.integer("echo_hold_ns", m.echo_hold_ns, "how long the remote held it when sending [ns]");
  v.number("port_value", m.port_value, "port unit", "the remote port's variable (wave v^r, energy in [J])");
}

}  // namespace telemanip::protocol
