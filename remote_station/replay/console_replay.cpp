#include "console_replay.hpp"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <chrono>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <thread>
#include <vector>

#include "telemanip/common/clock.hpp"
#include "telemanip/common/config_error.hpp"
#include "telemanip/common/snapshot.hpp"
#include "telemanip/common/units.hpp"
#include "telemanip/local/local_console.hpp"
#include "telemanip/recording/json_reader.hpp"
#include "telemanip/recording/mcap_reader.hpp"
#include "telemanip/remote/contact_estimator.hpp"
#include "telemanip/remote/remote_console.hpp"
#include "telemanip/remote/remote_events.hpp"

namespace telemanip::remote {

namespace {

using nlohmann::json;

// One recorded event on the timeline, in the order it happened.
struct Event {
  std::int64_t t_ns;
  int order;  // within one instant: what a tick read before what it wrote
  std::string topic;
  json message;
};

double number(const json& row, const char* name, double fallback = NAN) {
  const auto it = row.find(name);
  return it != row.end() && it->is_number() ? it->get<double>() : fallback;
}

protocol::DecodeStatus status_named(const std::string& name) {
  for (std::size_t i = 0; i < static_cast<std::size_t>(protocol::DecodeStatus::kCount); ++i)
    if (name == protocol::to_string(static_cast<protocol::DecodeStatus>(i)))
      return static_cast<protocol::DecodeStatus>(i);
  return protocol::DecodeStatus::kCount;
}

// A receiver's counters from the verdicts recorded so far.
void count_verdict(protocol::ReceiveCounters& rx, const json& m) {
  ++rx.datagrams;
  const auto s = status_named(m.value("verdict", ""));
  if (s == protocol::DecodeStatus::kOk) {
    if (!m.value("handshake", false)) ++rx.accepted;
  } else if (s != protocol::DecodeStatus::kCount) {
    ++rx.rejected[static_cast<std::size_t>(s)];
  }
}

RemoteStatus remote_status_of(const json& row, std::int64_t start_ns, std::uint16_t flags) {
  RemoteStatus s;
  s.t_s = number(row, "t_s", 0.0) - static_cast<double>(start_ns) * 1e-9;
  s.gamma_l_rad = number(row, "gamma_l_rx_rad", 0.0);
  s.gamma_r_rad = number(row, "gamma_r_rad", 0.0);
  s.gamma_true_rad = number(row, "gamma_true_rad");
  s.gamma_steps_rad = number(row, "gamma_steps_rad", 0.0);
  s.gamma_eq15_rad = number(row, "gamma_eq15_rad", 0.0);
  s.b = number(row, "b", 0.0) != 0.0;
  s.f_k_n = number(row, "fk_n", 0.0);
  s.d_k_mm = number(row, "dk_mm", 0.0);
  s.beta1_rad = number(row, "beta1_rad", 0.0);
  s.beta2_rad = number(row, "beta2_rad", 0.0);
  s.grasp = static_cast<protocol::GraspState>(static_cast<int>(number(row, "grasp_state", 0.0)));
  s.dropped = number(row, "object_dropped", 0.0) != 0.0;
  s.b_cause = static_cast<BCause>(static_cast<int>(number(row, "b_cause", 0.0)));
  s.hand_fault = s.b_cause == BCause::kHandFault;
  s.hand_fault_reason = s.hand_fault ? "recorded" : "";
  s.f1_true_n = number(row, "f1_true_n");
  s.f2_true_n = number(row, "f2_true_n");
  s.s_r = number(row, "s_r", 0.0);
  s.mu_hat = number(row, "mu_hat", 0.0);
  s.slip_alarm = number(row, "slip_alarm", 0.0) != 0.0;
  s.flags = flags;
  return s;
}

local::LocalStatus local_status_of(const json& row, std::int64_t start_ns) {
  local::LocalStatus s;
  s.t_s = number(row, "t_s", 0.0) - static_cast<double>(start_ns) * 1e-9;
  s.gamma_l_rad = number(row, "gamma_l_rad", 0.0);
  s.gamma_r_rad = number(row, "gamma_r_rx_rad", 0.0);
  s.tau_device_nm = number(row, "tau_device_nm", 0.0);
  s.b = number(row, "b_rx", 0.0) != 0.0;
  s.link = number(row, "link_ok", 0.0) != 0.0 ? local::LinkState::kOk : local::LinkState::kWaiting;
  s.grasp_state = static_cast<protocol::GraspState>(static_cast<int>(number(row, "grasp_state_rx", 0.0)));
  s.remote_flags = static_cast<std::uint16_t>(number(row, "remote_flags", 0.0));
  s.rtt_s = number(row, "rtt_s", 0.0);
  s.device_fault = number(row, "controller_fault", 0.0) != 0.0;
  s.device_fault_reason = s.device_fault ? "recorded" : "";
  return s;
}

// One part ("parameters", "labels") of a station's recorded schema file, or {}.
json schema_part(const json& schema, const char* part) {
  return schema.is_object() && schema.contains(part) ? schema[part] : json::object();
}

json recorded_schema(const recording::McapReadSummary& summary, const std::string& station) {
  return json::parse(recording::metadata_value(summary, "run", station + "_schema"), nullptr, false);
}

}  // namespace

ConsoleReplayResult replay_into_console(const std::string& recording, const console::ConsoleOptions& options,
                                        double speed) {
  std::vector<Event> events;
  static const std::map<std::string, int> kOrder = {{"/remote/command_received", 0},
                                                    {"/local/feedback_received", 0},
                                                    {"/remote/feedback_sent", 1},
                                                    {"/remote/tactile", 2},
                                                    {"/remote/joints", 2},
                                                    {"/remote", 3},
                                                    {"/local", 3}};
  const auto summary = recording::read_mcap(
      recording,
      [&](const recording::McapMessageView& m) {
        const auto it = kOrder.find(m.channel.topic);
        if (it == kOrder.end()) return;
        json j = json::parse(m.data, nullptr, false);
        if (!j.is_object()) return;
        events.push_back({static_cast<std::int64_t>(m.log_time_ns), it->second, m.channel.topic, std::move(j)});
      },
      true);
  std::stable_sort(events.begin(), events.end(), [](const Event& a, const Event& b) {
    return a.t_ns != b.t_ns ? a.t_ns < b.t_ns : a.order < b.order;
  });
  const bool has_local = std::any_of(events.begin(), events.end(), [](const Event& e) { return e.topic == "/local"; });
  const bool has_remote =
      std::any_of(events.begin(), events.end(), [](const Event& e) { return e.topic == "/remote"; });
  if (!has_local && !has_remote) throw ConfigError(recording + ": no /local or /remote rows to show");

  // The configurations the pages are drawn against, from the run's schema parameters.
  const json remote_schema = recorded_schema(summary, "remote");
  const json lp = schema_part(recorded_schema(summary, "local"), "parameters");
  const json rp = schema_part(remote_schema, "parameters");
  local::LocalConsoleConfig local_config;
  local_config.controller.k = lp.value("k", local_config.controller.k);
  local_config.controller.d = lp.value("d", local_config.controller.d);
  local_config.controller.p = lp.value("p", local_config.controller.p);
  local_config.controller.fk_scale = lp.value("fk_scale", local_config.controller.fk_scale);
  local_config.controller.max_device_torque_nm =
      lp.value("max_device_torque_nm", local_config.controller.max_device_torque_nm);
  local_config.controller.wall_stiffness =
      lp.value("wall_stiffness_nm_per_rad", local_config.controller.wall_stiffness);
  local_config.tbar_l_s = lp.value("tbar_l_s", local_config.tbar_l_s);
  local_config.tbar_r_s = lp.value("tbar_r_s", local_config.tbar_r_s);
  local_config.rate_hz = lp.value("rate_hz", local_config.rate_hz);
  RemoteConsoleConfig remote_config;
  remote_config.object = schema_part(remote_schema, "labels").value("object", "recorded");
  remote_config.f_d_n = rp.value("f_d_n", remote_config.f_d_n);
  remote_config.force_band_n = rp.value("force_band_n", remote_config.force_band_n);
  remote_config.alpha_rad = rp.value("alpha_rad", remote_config.alpha_rad);
  remote_config.tbar_r_s = lp.value("tbar_r_s", remote_config.tbar_r_s);

  const std::int64_t start_ns = events.front().t_ns;
  const std::int64_t unix_offset_ns = realtime_now_ns() - start_ns;  // the page's clock: now is the start
  Snapshot<local::LocalConsoleView> local_view;
  Snapshot<RemoteConsoleView> remote_view;
  local::LocalConsoleView first_local;
  first_local.tick_ns = first_local.start_ns = start_ns;
  RemoteConsoleView first_remote;
  first_remote.tick_ns = first_remote.start_ns = start_ns;
  local_view.publish(first_local);
  remote_view.publish(first_remote);
  std::string hello;
  if (has_local && has_remote) {
    hello = "[" + local::local_console_hello(local_config) + "," + remote_console_hello(remote_config) + "]";
  } else {
    hello = has_local ? local::local_console_hello(local_config) : remote_console_hello(remote_config);
  }
  console::ConsoleServer server(options, hello, [&] {
    const auto offset = unix_offset_ns;
    if (has_local && has_remote)
      return "[" + local::local_console_frame(local_view.read(), local_config, offset) + "," +
             remote_console_frame(remote_view.read(), remote_config, offset) + "]";
    return has_local ? local::local_console_frame(local_view.read(), local_config, offset)
                     : remote_console_frame(remote_view.read(), remote_config, offset);
  });
  spdlog::info("console: {} (replaying {} at {}x)", server.url(), recording, speed);

  HandReading reading;
  protocol::ReceiveCounters command_rx, feedback_rx;
  protocol::FeedbackMsg newest_feedback;
  std::uint16_t feedback_flags = 0;
  ConsoleReplayResult result;
  const auto wall_start = std::chrono::steady_clock::now();
  for (const Event& e : events) {
    const auto due = wall_start + std::chrono::nanoseconds(
                                      static_cast<std::int64_t>(static_cast<double>(e.t_ns - start_ns) / speed));
    std::this_thread::sleep_until(due);
    const json& m = e.message;
    if (e.topic == "/remote/command_received") {
      count_verdict(command_rx, m);
    } else if (e.topic == "/local/feedback_received") {
      count_verdict(feedback_rx, m);
      if (m.contains("message")) {
        recording::JsonReader r(m["message"]);
        protocol::visit_fields(newest_feedback, r);
      }
    } else if (e.topic == "/remote/feedback_sent") {
      feedback_flags = static_cast<std::uint16_t>(m.value("flags", 0));
    } else if (e.topic == "/remote/tactile") {
      IterationEvent it;
      recording::JsonReader r(m);
      visit_tactile_fields(it, r);
      reading.frames = it.frames;
      reading.contact = {estimate_contact(it.frames[0]), estimate_contact(it.frames[1])};
    } else if (e.topic == "/remote/joints") {
      IterationEvent it;
      recording::JsonReader r(m);
      visit_joint_fields(it, r);
      reading.q = it.q;
    } else if (e.topic == "/remote") {
      remote_view.publish(RemoteConsoleView{e.t_ns, start_ns, remote_status_of(m, start_ns, feedback_flags), reading,
                                            command_rx, 0, 0});
      ++result.frames;
    } else if (e.topic == "/local") {
      local_view.publish(
          local::LocalConsoleView{e.t_ns, start_ns, local_status_of(m, start_ns), newest_feedback, feedback_rx, 0, 0});
      ++result.frames;
    }
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(500));  // the last frame reaches the pages
  result.played_s = static_cast<double>(events.back().t_ns - start_ns) * 1e-9;
  result.frames_sent = server.counters().frames_sent.load();
  return result;
}

}  // namespace telemanip::remote
