#include "replay.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <map>
#include <nlohmann/json.hpp>

#include "telemanip/common/config_error.hpp"
#include "telemanip/common/json_fields.hpp"
#include "telemanip/recording/json_reader.hpp"
#include "telemanip/recording/mcap_reader.hpp"
#include "telemanip/remote/grasp_controller.hpp"
#include "telemanip/remote/remote_config_fields.hpp"
#include "telemanip/remote/remote_events.hpp"
#include "telemanip/remote/remote_port.hpp"

namespace telemanip::remote {

namespace {

using nlohmann::json;

// One recorded iteration, from its three channels, joined on its number.
struct RecordedIteration {
  IterationEvent event;
  json decision;  // the recorded /remote/decision message
  int parts = 0;  // 1 joints, 2 tactile, 4 decision
};

// The station's order within one tick: the channel tick (take) before the Checker tick.
struct Step {
  std::int64_t t_ns;
  int order;  // 0 take, 1 iteration
  std::size_t index;
};

template <typename T, typename Visit>
std::size_t read_into(const json& j, T& record, Visit visit) {
  recording::JsonReader r(j);
  visit(record, r);
  return r.missing();
}

std::string value_text(const json& j) {
  return j.is_null() ? "(absent)" : j.dump();
}

}  // namespace

std::optional<RemoteStationConfig> recorded_remote_config_if_any(const std::string& path) {
  const auto summary = recording::read_mcap_metadata(path);
  const std::string text = recording::metadata_value(summary, "remote_config", "json");
  if (text.empty()) return std::nullopt;
  RemoteStationConfig cfg;
  const json j = json::parse(text, nullptr, false);
  if (j.is_discarded()) throw ConfigError(path + ": the remote_config metadata is not JSON");
  recording::JsonReader r(j);
  visit_fields(cfg, r);
  if (r.missing() != 0)
    throw ConfigError(
        fmt::format("{}: the remote_config metadata lacks {} fields (another build's recording?)", path, r.missing()));
  return cfg;
}

RemoteStationConfig recorded_remote_config(const std::string& path) {
  const auto cfg = recorded_remote_config_if_any(path);
  if (!cfg) throw ConfigError(path + ": no remote_config metadata (not a --record of remote_station or telemanip_sim)");
  return *cfg;
}

ReplayResult replay_recording(const std::string& path, const RemoteStationConfig& cfg) {
  ReplayResult result;
  std::map<std::uint64_t, RecordedIteration> iterations;
  std::vector<CommandTakenEvent> takes;
  recording::read_mcap(
      path,
      [&](const recording::McapMessageView& m) {
        const auto& topic = m.channel.topic;
        const bool wanted = topic == "/remote/joints" || topic == "/remote/tactile" || topic == "/remote/decision" ||
                            topic == "/remote/command_taken";
        if (!wanted) return;
        const json j = json::parse(m.data, nullptr, false);
        if (j.is_discarded() || !j.is_object()) {
          ++result.unreadable;
          return;
        }
        if (topic == "/remote/command_taken") {
          CommandTakenEvent e;
          if (read_into(j, e, [](CommandTakenEvent& r, recording::JsonReader& v) { visit_fields(r, v); }) != 0)
            ++result.unreadable;
          takes.push_back(e);
          return;
        }
        const auto it = j.find("iteration");
        if (it == j.end() || !it->is_number_unsigned()) {
          ++result.unreadable;
          return;
        }
        auto& rec = iterations[it->get<std::uint64_t>()];
        std::size_t missing = 0;
        if (topic == "/remote/joints") {
          missing =
              read_into(j, rec.event, [](IterationEvent& r, recording::JsonReader& v) { visit_joint_fields(r, v); });
          rec.parts |= 1;
        } else if (topic == "/remote/tactile") {
          missing =
              read_into(j, rec.event, [](IterationEvent& r, recording::JsonReader& v) { visit_tactile_fields(r, v); });
          rec.parts |= 2;
        } else {
          rec.decision = j;
          rec.parts |= 4;
        }
        if (missing != 0) ++result.unreadable;
      },
      true);

  std::vector<Step> steps;
  for (std::size_t i = 0; i < takes.size(); ++i) steps.push_back({takes[i].t_ns, 0, i});
  std::vector<const RecordedIteration*> its;
  std::uint64_t expected = 1;
  for (const auto& [n, rec] : iterations) {
    // Missing altogether, or missing one of its three channels: not replayed, counted once.
    if (n > expected) result.iteration_gaps += n - expected;
    expected = n + 1;
    if (rec.parts != 7) {
      ++result.iteration_gaps;
      continue;
    }
    steps.push_back({rec.event.t_ns, 1, its.size()});
    its.push_back(&rec);
  }
  std::stable_sort(steps.begin(), steps.end(),
                   [](const Step& a, const Step& b) { return a.t_ns != b.t_ns ? a.t_ns < b.t_ns : a.order < b.order; });

  GraspController grasp(cfg);
  RemotePort port(cfg.ports);
  grasp.start();
  std::map<std::string, std::uint64_t> by_field;
  JsonFields out(JsonFields::Mode::kMessage);
  for (const Step& s : steps) {
    if (s.order == 0) {
      port.take(takes[s.index].msg, takes[s.index].receive_ns);
      ++result.commands_taken;
      continue;
    }
    const RecordedIteration& rec = *its[s.index];
    const GraspDecision d = grasp.decide(grasp_input(rec.event), port);
    IterationEvent replayed = rec.event;
    replayed.decision = decision_fields(d, grasp);
    out.clear();
    visit_decision_fields(replayed, out);
    const json now = json::parse(out.finish());
    const json was_flat = rec.decision.flatten(), now_flat = now.flatten();
    ++result.iterations;
    bool differs = false;
    auto compare = [&](const std::string& key, const json& a, const json& b) {
      if (a == b) return;
      differs = true;
      ++by_field[key.substr(1)];
      result.differences.push_back({rec.event.iteration, static_cast<double>(rec.event.t_ns) * 1e-9, key.substr(1),
                                    value_text(a), value_text(b)});
      if (key == "/b") ++result.b_differing;
    };
    for (const auto& [key, value] : was_flat.items()) {
      const auto other = now_flat.find(key);
      compare(key, value, other == now_flat.end() ? json() : *other);
    }
    for (const auto& [key, value] : now_flat.items())
      if (!was_flat.contains(key)) compare(key, json(), value);
    if (differs) {
      ++result.iterations_differing;
      if (result.first_differing_iteration == 0) result.first_differing_iteration = rec.event.iteration;
    }
  }
  result.by_field.assign(by_field.begin(), by_field.end());
  std::sort(result.by_field.begin(), result.by_field.end(),
            [](const auto& a, const auto& b) { return a.second > b.second; });
  return result;
}

}  // namespace telemanip::remote
