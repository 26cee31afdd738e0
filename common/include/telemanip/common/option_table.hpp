#pragma once
// One option table per program. Each entry holds the option's name, the member it sets, its
// unit, its range, the conversion into the member's unit and its help text; the command line
// and the TOML config (CLI11), the range checks with their one-line errors, --help and the
// README's option tables (`PROGRAM --options-json`, tools/refresh_docs.py --options) all come
// from it. An option the runner shares with a station is declared by the same add_*_options()
// function, once.
//
//   OptionTable t;
//   t.group("control").number("--dgamma-deg", cfg.dgamma_rad, "deg", Range::open_closed(0, 5),
//                             "rotation step per Checker iteration", kDegToRad);
//   cli.add(t);  cli.parse(argc, argv);   // (CommandLine) cfg.dgamma_rad now in rad, checked
#include <cstdint>
#include <functional>
#include <limits>
#include <memory>
#include <string>
#include <utility>
#include <vector>

// CLI::App is only named here: CLI11 is header-only and costs ~5 s of compile time per TU at
// -O2, so of the programs' code only option_table.cpp and command_line.cpp (which the mains
// use) include it, and of the tests the two that drive a CLI::App themselves.
namespace CLI {
class App;
}  // namespace CLI

namespace telemanip {

// Allowed values in the option's own unit. Open ends are written ( ), closed [ ].
struct Range {
  double min = -std::numeric_limits<double>::infinity();
  double max = std::numeric_limits<double>::infinity();
  bool min_open = false, max_open = false;

  static Range any() { return {}; }
  static Range positive() { return {0.0, std::numeric_limits<double>::infinity(), true, false}; }
  static Range at_least(double lo) { return {lo, std::numeric_limits<double>::infinity(), false, false}; }
  static Range closed(double lo, double hi) { return {lo, hi, false, false}; }
  static Range open_closed(double lo, double hi) { return {lo, hi, true, false}; }
  bool contains(double v) const;
  std::string text() const;  // "> 0", "[10, 20000]", "(0, 5]", "any"
};

class OptionTable {
 public:
  OptionTable();
  ~OptionTable();
  OptionTable(const OptionTable&) = delete;
  OptionTable& operator=(const OptionTable&) = delete;

  // The group the entries that follow belong to (--help sections, README tables).
  OptionTable& group(std::string name);
  // A real number given in `unit`; the member receives value * to_member (kDegToRad: an option
  // in deg stored in rad). The member's initial value, divided by to_member, is the default.
  // A NaN default means "decided at start" and auto_text says how; it is not range-checked.
  OptionTable& number(std::string name, double& member, std::string unit, Range range, std::string help,
                      double to_member = 1.0, std::string auto_text = "");
  OptionTable& integer(std::string name, int& member, std::string unit, Range range, std::string help);
  OptionTable& count(std::string name, std::uint64_t& member, std::string help);
  // Free text (an address, a file, a SPEC); metavar names it in --help ("ADDR:PORT").
  OptionTable& text(std::string name, std::string& member, std::string metavar, std::string help);
  // One of the named levels; the member receives the level's value.
  template <class E>
  OptionTable& choice(std::string name, E& member, std::vector<std::pair<std::string, E>> levels, std::string help);
  OptionTable& flag(std::string name, bool& member, std::string help);

  // Registers every entry with app, and the hidden --options-json (the table as JSON, for the
  // README). Call once, after the entries.
  void add_to(CLI::App& app);
  // After parsing: true when --options-json was given (print json() and exit 0).
  bool options_json_asked() const { return options_json_asked_; }
  // After parsing: checks every value against its range and writes the members; throws
  // ConfigError with one line ("--fd must be in (0, 20] N (got 25)").
  void finish();
  // After finish(): every option's value in force, in its own unit, in table order (--record
  // keeps them as the "options" metadata of the recording).
  std::vector<std::pair<std::string, std::string>> resolved() const;
  // [{"group", "name", "kind", "unit", "default", "range", "levels", "help"}], in table order.
  std::string json() const;

 private:
  struct Entry;
  Entry& add(std::string name, std::string kind, std::string unit, std::string help);
  void add_choice(std::string name, std::vector<std::string> level_names, int initial,
                  std::function<void(int)> set_level, std::string help);

  std::vector<std::unique_ptr<Entry>> entries_;
  std::string group_;
  bool options_json_asked_ = false;
};

template <class E>
OptionTable& OptionTable::choice(std::string name, E& member, std::vector<std::pair<std::string, E>> levels,
                                 std::string help) {
  std::vector<std::string> names;
  int initial = 0;
  for (std::size_t i = 0; i < levels.size(); ++i) {
    names.push_back(levels[i].first);
    if (levels[i].second == member) initial = static_cast<int>(i);
  }
  add_choice(
      std::move(name), std::move(names), initial,
      [&member, values = std::move(levels)](int i) { member = values[static_cast<std::size_t>(i)].second; },
      std::move(help));
  return *this;
}

}  // namespace telemanip
