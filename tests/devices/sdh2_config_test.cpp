// The hand configuration file: defaults are the SDH2's, every key is checked, and a bad file
// stops the program with one line naming the file and the key.
#include <gtest/gtest.h>

#include "telemanip/common/config_error.hpp"
#include "telemanip/devices/sdh2/sdh2_hand_config.hpp"

using namespace telemanip;
using namespace telemanip::devices;

TEST(Sdh2HandConfig, AnEmptyFileIsTheSdh2sDefaults) {
  const Sdh2HandConfig c = parse_sdh2_hand_config("", "hand.toml");
  EXPECT_EQ(c.pinch[0].axes, (std::array<int, 2>{1, 2}));
  EXPECT_EQ(c.pinch[1].axes, (std::array<int, 2>{5, 6}));
  EXPECT_DOUBLE_EQ(c.base_deg, 90.0);
  EXPECT_EQ(c.left_matrix, 1);
  EXPECT_EQ(c.right_matrix, 5);
}

TEST(Sdh2HandConfig, TheShippedFileSaysWhatTheDefaultsAre) {
  const Sdh2HandConfig file = load_sdh2_hand_config(SHIPPED_SDH2_CONFIG), d;
  EXPECT_EQ(file.sdh2_port, d.sdh2_port);
  EXPECT_EQ(file.dsa_port, d.dsa_port);
  EXPECT_EQ(file.velocity_deg_s, d.velocity_deg_s);
  EXPECT_EQ(file.current_limit_a, d.current_limit_a);
  EXPECT_EQ(file.hold_current_a, d.hold_current_a);
  EXPECT_DOUBLE_EQ(file.newton_per_count, d.newton_per_count);
  EXPECT_DOUBLE_EQ(file.frame_timeout_ms, d.frame_timeout_ms);
  EXPECT_EQ(file.tare_frames, d.tare_frames);
  EXPECT_DOUBLE_EQ(file.behind_deg, d.behind_deg);
  EXPECT_DOUBLE_EQ(file.follow_error_deg, d.follow_error_deg);
}

TEST(Sdh2HandConfig, ValuesAreReadAndChecked) {
  const Sdh2HandConfig c = parse_sdh2_hand_config(
      "[sdh2]\nport = \"tcp:192.168.1.42:23\"\nleft_axes = [5, 6]\nright_axes = [1, 2]\nleft_sign = [-1, 1]\n"
      "grip_current_a = [0.5, 0.4, 0.4, 0.4, 0.4, 0.4, 0.4]\n[dsa]\nnewton_per_count = 0.001\nmirror_columns = true\n",
      "hand.toml");
  EXPECT_EQ(c.sdh2_port, "tcp:192.168.1.42:23");
  EXPECT_EQ(c.pinch[0].axes[0], 5);
  EXPECT_DOUBLE_EQ(c.pinch[0].sign[0], -1.0);
  EXPECT_DOUBLE_EQ(c.grip_current_a[1], 0.4);
  EXPECT_DOUBLE_EQ(c.newton_per_count, 0.001);
  EXPECT_TRUE(c.mirror_columns);
}

TEST(Sdh2HandConfig, BadFilesSayWhereInOneLine) {
  const auto message = [](const std::string& text) {
    try {
      parse_sdh2_hand_config(text, "hand.toml");
    } catch (const ConfigError& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  EXPECT_NE(message("[sdh2]\nbase = 90\n").find("sdh2.base: unknown key"), std::string::npos);
  EXPECT_NE(message("[hand]\n").find("unknown section"), std::string::npos);
  EXPECT_NE(message("[sdh2]\ngrip_current_a = [2, 0, 0, 0, 0, 0, 0]\n").find("sdh2.grip_current_a"), std::string::npos);
  EXPECT_NE(message("[sdh2]\nleft_axes = [1, 2]\nright_axes = [2, 6]\n").find("different"), std::string::npos);
  EXPECT_NE(message("[dsa]\nleft_matrix = 2\n").find("distal"), std::string::npos);
  EXPECT_NE(message("[sdh2]\nbehind_deg = 4\n").find("sdh2.behind_deg: at most follow_error_deg"), std::string::npos);
  EXPECT_NE(message("[sdh2\n").find("hand.toml"), std::string::npos);
  for (const char* bad : {"[sdh2]\nbase = 90\n", "[sdh2]\nleft_sign = [0.5, 1]\n"}) {
    EXPECT_EQ(message(bad).find('\n'), std::string::npos) << "more than one line";
  }
}
