#include "telemanip/common/option_table.hpp"

#include <cmath>
#include <optional>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "telemanip/common/cli.hpp"
#include "telemanip/common/config_error.hpp"

namespace telemanip {

bool Range::contains(double v) const {
  if (std::isnan(v)) return false;
  const bool above = min_open ? v > min : v >= min;
  const bool below = max_open ? v < max : v <= max;
  return above && below;
}

std::string Range::text() const {
  const bool lo = std::isfinite(min), hi = std::isfinite(max);
  if (!lo && !hi) return "any";
  if (!hi) return fmt::format("{} {}", min_open ? ">" : ">=", min);
  if (!lo) return fmt::format("{} {}", max_open ? "<" : "<=", max);
  return fmt::format("in {}{}, {}{}", min_open ? "(" : "[", min, max, max_open ? ")" : "]");
}

struct OptionTable::Entry {
  std::string group, name, kind, unit, help, default_text;
  std::optional<Range> range;
  std::vector<std::string> levels;
  std::function<void(CLI::App&, Entry&)> register_with;
  std::function<void(const Entry&)> finish;
  std::function<std::string(const Entry&)> current;  // the value in force, in the option's unit
  // The value as given, in the option's own unit (number and choice entries).
  double staged_number = 0.0;
  std::string staged_text;
};

OptionTable::OptionTable() = default;
OptionTable::~OptionTable() = default;

OptionTable& OptionTable::group(std::string name) {
  group_ = std::move(name);
  return *this;
}

OptionTable::Entry& OptionTable::add(std::string name, std::string kind, std::string unit, std::string help) {
  auto e = std::make_unique<Entry>();
  e->group = group_;
  e->name = std::move(name);
  e->kind = std::move(kind);
  e->unit = std::move(unit);
  e->help = std::move(help);
  entries_.push_back(std::move(e));
  return *entries_.back();
}

namespace {
std::string with_unit(const std::string& help, const std::string& unit) {
  return unit.empty() || unit == "1" ? help : help + " [" + unit + "]";
}
std::string unit_suffix(const std::string& unit) {
  return unit.empty() || unit == "1" ? "" : " " + unit;
}
}  // namespace

OptionTable& OptionTable::number(std::string name, double& member, std::string unit, Range range, std::string help,
                                 double to_member, std::string auto_text) {
  Entry& e = add(std::move(name), "number", std::move(unit), std::move(help));
  e.range = range;
  e.staged_number = member / to_member;
  const bool automatic = std::isnan(e.staged_number);
  e.default_text = automatic ? "auto" : fmt::format("{:.6g}", e.staged_number);
  if (automatic) e.help += "; default: " + auto_text;
  e.register_with = [automatic](CLI::App& app, Entry& self) {
    auto* opt = app.add_option(self.name, self.staged_number, with_unit(self.help, self.unit));
    if (!automatic) opt->capture_default_str();
    opt->group(self.group);
  };
  // 12 digits: a value given in deg reads back as given, not as its round trip through rad.
  e.current = [&member, to_member](const Entry&) { return fmt::format("{:.12g}", member / to_member); };
  e.finish = [&member, to_member, automatic, initial = e.staged_number](const Entry& self) {
    const double v = self.staged_number;
    if (automatic && std::isnan(v)) {
      member = v;
      return;
    }
    if (!std::isfinite(v) || !self.range->contains(v)) {
      throw ConfigError(
          fmt::format("{} must be {}{} (got {})", self.name, self.range->text(), unit_suffix(self.unit), v));
    }
    // An untouched default keeps the member's own value: a round trip through the option's
    // unit (rad -> deg -> rad) may move it by one ulp, and the runner's output is bit-exact.
    if (v != initial) member = v * to_member;
  };
  return *this;
}

OptionTable& OptionTable::integer(std::string name, int& member, std::string unit, Range range, std::string help) {
  Entry& e = add(std::move(name), "integer", std::move(unit), std::move(help));
  e.range = range;
  e.default_text = std::to_string(member);
  e.current = [&member](const Entry&) { return std::to_string(member); };
  e.register_with = [&member](CLI::App& app, Entry& self) {
    app.add_option(self.name, member, with_unit(self.help, self.unit))->capture_default_str()->group(self.group);
  };
  e.finish = [&member](const Entry& self) {
    if (!self.range->contains(member)) {
      throw ConfigError(
          fmt::format("{} must be {}{} (got {})", self.name, self.range->text(), unit_suffix(self.unit), member));
    }
  };
  return *this;
}

OptionTable& OptionTable::count(std::string name, std::uint64_t& member, std::string help) {
  Entry& e = add(std::move(name), "count", "", std::move(help));
  e.default_text = std::to_string(member);
  e.current = [&member](const Entry&) { return std::to_string(member); };
  e.register_with = [&member](CLI::App& app, Entry& self) {
    app.add_option(self.name, member, self.help)->capture_default_str()->group(self.group);
  };
  return *this;
}

OptionTable& OptionTable::text(std::string name, std::string& member, std::string metavar, std::string help) {
  Entry& e = add(std::move(name), "text", "", std::move(help));
  e.default_text = member;
  e.current = [&member](const Entry&) { return member; };
  e.register_with = [&member, metavar](CLI::App& app, Entry& self) {
    auto* opt = app.add_option(self.name, member, self.help);
    if (!member.empty()) opt->capture_default_str();
    opt->type_name(metavar)->group(self.group);
  };
  return *this;
}

void OptionTable::add_choice(std::string name, std::vector<std::string> level_names, int initial,
                             std::function<void(int)> set_level, std::string help) {
  Entry& e = add(std::move(name), "choice", "", std::move(help));
  e.levels = std::move(level_names);
  e.staged_text = e.levels.at(static_cast<std::size_t>(initial));
  e.default_text = e.staged_text;
  e.current = [](const Entry& self) { return self.staged_text; };
  e.register_with = [](CLI::App& app, Entry& self) {
    std::string names;
    for (const auto& l : self.levels) names += (names.empty() ? "" : "|") + l;
    app.add_option(self.name, self.staged_text, self.help)->capture_default_str()->type_name(names)->group(self.group);
  };
  e.finish = [set = std::move(set_level)](const Entry& self) {
    for (std::size_t i = 0; i < self.levels.size(); ++i) {
      if (self.levels[i] == self.staged_text) return set(static_cast<int>(i));
    }
    std::string names;
    for (std::size_t i = 0; i < self.levels.size(); ++i) {
      names += (i == 0 ? "" : (i + 1 == self.levels.size() ? " or " : ", ")) + self.levels[i];
    }
    throw ConfigError(fmt::format("{} must be {} (got '{}')", self.name, names, self.staged_text));
  };
}

OptionTable& OptionTable::flag(std::string name, bool& member, std::string help) {
  Entry& e = add(std::move(name), "flag", "", std::move(help));
  e.default_text = member ? "on" : "off";
  e.current = [&member](const Entry&) { return std::string(member ? "on" : "off"); };
  e.register_with = [&member](CLI::App& app, Entry& self) {
    app.add_flag(self.name, member, self.help)->group(self.group);
  };
  return *this;
}

void OptionTable::add_to(CLI::App& app) {
  for (auto& e : entries_) e->register_with(app, *e);
  // An empty group hides the flag from --help: it is for tools/refresh_docs.py.
  app.add_flag("--options-json", options_json_asked_, "print the option table as JSON and exit")->group("");
}

void OptionTable::finish() {
  for (const auto& e : entries_) {
    if (e->finish) e->finish(*e);
  }
}

std::vector<std::pair<std::string, std::string>> OptionTable::resolved() const {
  std::vector<std::pair<std::string, std::string>> out;
  for (const auto& e : entries_)
    if (e->current) out.emplace_back(e->name, e->current(*e));
  return out;
}

std::string OptionTable::json() const {
  nlohmann::ordered_json out = nlohmann::ordered_json::array();
  for (const auto& e : entries_) {
    nlohmann::ordered_json j{{"group", e->group},          {"name", e->name}, {"kind", e->kind}, {"unit", e->unit},
                             {"default", e->default_text}, {"help", e->help}};
    if (e->range) j["range"] = e->range->text();
    if (!e->levels.empty()) j["levels"] = e->levels;
    out.push_back(std::move(j));
  }
  return out.dump(1) + "\n";
}

}  // namespace telemanip
