// The console's configuration rules and its token; the server itself is tested in a real
// browser (tests/integration/test_console.py).
#include <gtest/gtest.h>
#include <CLI/CLI.hpp>

#include <algorithm>
#include <array>
#include <string>
#include <vector>

#include "telemanip/common/config_error.hpp"
#include "telemanip/console/console_options.hpp"
#include "telemanip/protocol/messages.hpp"

using namespace telemanip;

TEST(Console, OffUnlessAsked) {
  console::ConsoleCli cli;
  EXPECT_FALSE(console::finish_console_options(cli, nullptr, 0).has_value());
}

TEST(Console, WithoutAKeyOnlyLoopback) {
  console::ConsoleCli cli;
  cli.bind = "127.0.0.1:0";
  const auto o = console::finish_console_options(cli, nullptr, 0);
  ASSERT_TRUE(o.has_value());
  EXPECT_TRUE(o->token.empty());
  cli.bind = "[::1]:8080";
  EXPECT_TRUE(console::finish_console_options(cli, nullptr, 0).has_value());
  for (const char* open : {"0.0.0.0:8080", "192.168.1.20:8080", "[::]:8080"}) {
    cli.bind = open;
    EXPECT_THROW(console::finish_console_options(cli, nullptr, 0), ConfigError) << open;
  }
}

TEST(Console, WithAKeyEveryAddressNeedsTheToken) {
  std::array<unsigned char, 32> key{};
  key.fill(7);
  console::ConsoleCli cli;
  cli.bind = "0.0.0.0:8080";
  const auto o = console::finish_console_options(cli, key.data(), key.size());
  ASSERT_TRUE(o.has_value());
  EXPECT_EQ(o->token.size(), 32u);  // 128 bits in hex
  EXPECT_EQ(o->token, console::console_token(key.data(), key.size()));
  key[0] ^= 1;
  EXPECT_NE(o->token, console::console_token(key.data(), key.size()));  // another key, another token
}

// The console's options parsed through their table, as the programs do.
void parse_console_options(console::ConsoleCli& cli, std::vector<std::string> args) {
  CLI::App app;
  OptionTable table;
  console::add_console_options(table, cli);
  table.add_to(app);
  std::reverse(args.begin(), args.end());  // CLI11 takes the arguments in reverse order
  app.parse(args);
  table.finish();
}

TEST(Console, BadLimitsStopTheStart) {
  console::ConsoleCli cli;
  EXPECT_THROW(parse_console_options(cli, {"--console", "127.0.0.1:0", "--console-max-clients", "0"}), ConfigError);
  EXPECT_THROW(parse_console_options(cli, {"--console-max-clients", "1001"}), ConfigError);
  EXPECT_THROW(parse_console_options(cli, {"--console-rate-hz", "0"}), ConfigError);
  EXPECT_NO_THROW(parse_console_options(cli, {"--console-max-clients", "20", "--console-rate-hz", "30"}));
  EXPECT_EQ(cli.max_clients, 20);
  cli.bind = "not-an-endpoint";
  EXPECT_THROW(console::finish_console_options(cli, nullptr, 0), ConfigError);
}

TEST(Console, TheCauseOfBTravelsInTheFeedbackFlags) {
  EXPECT_STREQ(protocol::b_cause_name(0), "none");
  EXPECT_STREQ(protocol::b_cause_name(protocol::kFlagCauseFrictionCone | protocol::kFlagRefusedPositive),
               "friction_cone");
  EXPECT_STREQ(protocol::b_cause_name(protocol::kFlagCauseReach), "reach");
  EXPECT_STREQ(protocol::b_cause_name(protocol::kFlagCauseNoContact), "no_contact");
}
