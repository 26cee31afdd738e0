// The console's configuration rules and its token; the server itself is tested in a real
// browser (tests/integration/test_console.py).
#include <gtest/gtest.h>

#include <array>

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

TEST(Console, BadLimitsStopTheStart) {
  console::ConsoleCli cli;
  cli.bind = "127.0.0.1:0";
  cli.max_clients = 0;
  EXPECT_THROW(console::finish_console_options(cli, nullptr, 0), ConfigError);
  cli.max_clients = 20;
  cli.rate_hz = 0;
  EXPECT_THROW(console::finish_console_options(cli, nullptr, 0), ConfigError);
  cli.rate_hz = 30;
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
