// One option table per program: the command line, the TOML config, the range checks and the
// README's tables come from the same entries.
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "telemanip/common/cli.hpp"
#include "telemanip/common/config_error.hpp"
#include "telemanip/common/option_table.hpp"

using namespace telemanip;

namespace {

enum class DemoMode { kSlow, kFast };

struct Demo {
  double step_rad = 0.049;  // in deg not a round number: (0.049 / k) * k != 0.049
  double force_n = 5.0;
  double stiffness = NAN;  // auto
  int clients = 32;
  DemoMode mode = DemoMode::kSlow;
  std::string object = "box40";
  bool verbose = false;
};

constexpr double kDegToRadTest = 3.141592653589793 / 180.0;

void declare(OptionTable& t, Demo& d) {
  t.group("demo");
  t.number("--step-deg", d.step_rad, "deg", Range::open_closed(0, 5), "a step", kDegToRadTest);
  t.number("--force", d.force_n, "N", Range::open_closed(0, 20), "a force");
  t.number("--stiffness", d.stiffness, "Nm/rad", Range::at_least(0), "a spring", 1.0, "half the bound");
  t.integer("--clients", d.clients, "", Range::closed(1, 1000), "clients");
  t.choice("--mode", d.mode, {{"slow", DemoMode::kSlow}, {"fast", DemoMode::kFast}}, "a mode");
  t.text("--object", d.object, "NAME", "an object");
  t.flag("--verbose", d.verbose, "talk");
}

// Parses args through a fresh table, as a program does; returns what the members hold.
Demo parse(std::vector<std::string> args) {
  Demo d;
  CLI::App app;
  enable_config_file(app);
  OptionTable t;
  declare(t, d);
  t.add_to(app);
  std::reverse(args.begin(), args.end());  // CLI11 takes the arguments in reverse order
  app.parse(args);
  t.finish();
  return d;
}

std::string error_of(std::vector<std::string> args) {
  try {
    parse(std::move(args));
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST(OptionTable, ValuesAreConvertedIntoTheMembersUnit) {
  const Demo d = parse({"--step-deg", "2", "--force", "7.5", "--mode", "fast", "--object", "cyl", "--verbose"});
  EXPECT_DOUBLE_EQ(d.step_rad, 2 * kDegToRadTest);
  EXPECT_EQ(d.force_n, 7.5);
  EXPECT_EQ(d.mode, DemoMode::kFast);
  EXPECT_EQ(d.object, "cyl");
  EXPECT_TRUE(d.verbose);
}

TEST(OptionTable, AnUntouchedDefaultKeepsTheMemberBitForBit) {
  const Demo defaults;
  const Demo d = parse({});
  EXPECT_EQ(d.step_rad, defaults.step_rad);  // not rad -> deg -> rad
  EXPECT_TRUE(std::isnan(d.stiffness));      // "auto" stays auto
  EXPECT_EQ(d.mode, DemoMode::kSlow);
}

TEST(OptionTable, AValueOutsideItsRangeIsOneLineWithTheRangeAndTheUnit) {
  EXPECT_EQ(error_of({"--force", "25"}), "--force must be in (0, 20] N (got 25)");
  EXPECT_EQ(error_of({"--force", "0"}), "--force must be in (0, 20] N (got 0)");
  EXPECT_EQ(error_of({"--step-deg", "nan"}), "--step-deg must be in (0, 5] deg (got nan)");
  EXPECT_EQ(error_of({"--stiffness", "-1"}), "--stiffness must be >= 0 Nm/rad (got -1)");
  EXPECT_EQ(error_of({"--clients", "0"}), "--clients must be in [1, 1000] (got 0)");
  EXPECT_EQ(error_of({"--mode", "warp"}), "--mode must be slow or fast (got 'warp')");
  EXPECT_EQ(error_of({"--force", "20", "--stiffness", "3"}), "");
}

TEST(OptionTable, TheTomlConfigTakesTheSameNamesAndRanges) {
  const auto path = std::filesystem::temp_directory_path() / ("telemanip_opts_" + std::to_string(getpid()) + ".toml");
  std::ofstream(path) << "force = 9.0\nstep-deg = 1.0\nmode = \"fast\"\n";
  const Demo d = parse({"--config", path.string()});
  EXPECT_EQ(d.force_n, 9.0);
  EXPECT_DOUBLE_EQ(d.step_rad, kDegToRadTest);
  EXPECT_EQ(d.mode, DemoMode::kFast);
  std::ofstream(path) << "force = 90.0\n";
  EXPECT_EQ(error_of({"--config", path.string()}), "--force must be in (0, 20] N (got 90)");
  std::filesystem::remove(path);
}

TEST(OptionTable, TheJsonListsEveryEntryWithItsUnitRangeAndDefault) {
  Demo d;
  OptionTable t;
  declare(t, d);
  const auto j = nlohmann::json::parse(t.json());
  ASSERT_EQ(j.size(), 7u);
  EXPECT_EQ(j[0]["name"], "--step-deg");
  EXPECT_EQ(j[0]["group"], "demo");
  EXPECT_EQ(j[0]["unit"], "deg");
  EXPECT_EQ(j[0]["default"], "2.80749");  // 0.049 rad in deg, 6 digits
  EXPECT_EQ(j[0]["range"], "in (0, 5]");
  EXPECT_EQ(j[2]["default"], "auto");
  EXPECT_NE(j[2]["help"].get<std::string>().find("half the bound"), std::string::npos);
  EXPECT_EQ(j[4]["levels"], nlohmann::json::array({"slow", "fast"}));
  EXPECT_EQ(j[6]["kind"], "flag");
}

// What --record keeps as the recording's "options" metadata: every option's value in force, in
// the option's own unit, given or default.
TEST(OptionTable, TheResolvedValuesAreEveryOptionInItsOwnUnit) {
  Demo d;
  CLI::App app;
  OptionTable t;
  declare(t, d);
  t.add_to(app);
  std::vector<std::string> args = {"--step-deg", "2", "--mode", "fast", "--verbose"};
  std::reverse(args.begin(), args.end());
  app.parse(args);
  t.finish();
  const auto r = t.resolved();
  ASSERT_EQ(r.size(), 7u);
  const auto value = [&](const std::string& name) {
    for (const auto& [n, v] : r)
      if (n == name) return v;
    return std::string("(none)");
  };
  EXPECT_EQ(value("--step-deg"), "2");  // deg, as given, not the member's rad
  EXPECT_EQ(value("--force"), "5");     // the default
  EXPECT_EQ(value("--stiffness"), "nan");
  EXPECT_EQ(value("--clients"), "32");
  EXPECT_EQ(value("--mode"), "fast");
  EXPECT_EQ(value("--object"), "box40");
  EXPECT_EQ(value("--verbose"), "on");
}
