#include "telemanip/sim/operator_profile.hpp"
#include "telemanip/common/units.hpp"

#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>

#include "telemanip/common/config_error.hpp"

using telemanip::kDegToRad;

using namespace telemanip;
using namespace telemanip::sim;

namespace {
std::string write_temp(const std::string& name, const std::string& text) {
  const auto p = std::filesystem::temp_directory_path() / name;
  std::ofstream(p) << text;
  return p.string();
}
}  // namespace

TEST(OperatorProfile, PaperProfileHasThreePushesBeyondReachHeldSeveralSeconds) {
  const auto p = OperatorProfile::from_name_or_file("paper");
  int pushes = 0;
  double held_s = 0;
  bool in_push = false;
  for (double t = 0; t <= 60.0; t += 0.01) {
    const bool beyond = std::abs(p.gamma_target_rad(t)) >= 20 * kDegToRad;
    if (beyond) held_s += 0.01;
    if (beyond && !in_push) ++pushes;
    if (!beyond && in_push) {
      EXPECT_GE(held_s, 5.0);
      held_s = 0;
    }
    in_push = beyond;
  }
  EXPECT_EQ(pushes, 3);
  EXPECT_NEAR(p.gamma_target_rad(10.0), 8 * kDegToRad, 1e-12);
}

TEST(OperatorProfile, BuiltInsExist) {
  for (const char* n : {"paper", "sine", "steps", "hold"}) EXPECT_NO_THROW(OperatorProfile::from_name_or_file(n));
  EXPECT_DOUBLE_EQ(OperatorProfile::from_name_or_file("hold").gamma_target_rad(30), 0.0);
}

TEST(OperatorProfile, CsvInterpolatesAndHolds) {
  const auto path = write_temp("telemanip_op.csv", "t_s,gamma_target_rad\n0,0\n2,0.2\n4,-0.2\n");
  const auto p = OperatorProfile::from_name_or_file(path);
  EXPECT_NEAR(p.gamma_target_rad(1.0), 0.1, 1e-12);
  EXPECT_NEAR(p.gamma_target_rad(3.0), 0.0, 1e-12);
  EXPECT_NEAR(p.gamma_target_rad(9.0), -0.2, 1e-12);
}

TEST(OperatorProfile, BadFilesNameTheLine) {
  const std::pair<std::string, std::string> cases[] = {
      {"t_s,gamma_target_rad\n0,0\n1,abc\n", "line 3"},
      {"0,0\n1\n", "line 2"},
      {"0,0\n1,0.1\n0.5,0.2\n", "line 3"},
      {"0,0,7\n", "line 1"},
  };
  for (const auto& [text, where] : cases) {
    const auto path = write_temp("telemanip_bad_op.csv", text);
    try {
      OperatorProfile::from_name_or_file(path);
      FAIL() << text;
    } catch (const ConfigError& e) {
      EXPECT_NE(std::string(e.what()).find(where), std::string::npos) << e.what();
    }
  }
  EXPECT_THROW(OperatorProfile::from_name_or_file("/no/such/profile.csv"), ConfigError);
}
