#include "telemanip/sim/object_spec.hpp"

#include <gtest/gtest.h>

#include "telemanip/common/config_error.hpp"
#include "telemanip/sim/mujoco_hand.hpp"

using namespace telemanip;
using namespace telemanip::remote;
using namespace telemanip::sim;

TEST(ObjectSpec, AtLeastSixShippedObjectsCoverTheRanges) {
  const auto names = shipped_object_names();
  ASSERT_GE(names.size(), 6u);
  std::set<std::string> shapes;
  double min_w = 1e9, max_w = 0, min_m = 1e9, max_m = 0, min_mu = 1e9, max_mu = 0;
  for (const auto& n : names) {
    const auto o = load_object(n);
    shapes.insert(o.shape);
    min_w = std::min(min_w, 2e3 * o.half_width_x_m());
    max_w = std::max(max_w, 2e3 * o.half_width_x_m());
    min_m = std::min(min_m, o.mass_kg);
    max_m = std::max(max_m, o.mass_kg);
    min_mu = std::min(min_mu, o.friction);
    max_mu = std::max(max_mu, o.friction);
    MujocoHand hand(o);  // every shipped object builds a valid MuJoCo model
    EXPECT_EQ(hand.configure(0.001), HandStatus::kOk) << n;
  }
  EXPECT_EQ(shapes.size(), 5u);
  EXPECT_LE(min_w, 30.0);
  EXPECT_GE(max_w, 55.0);
  EXPECT_LE(min_m, 0.02);
  EXPECT_GE(max_m, 0.3);
  EXPECT_LE(min_mu, 0.45);
  EXPECT_GE(max_mu, 1.2);
}

TEST(ObjectSpec, BadFilesNameTheKey) {
  const std::pair<const char*, const char*> cases[] = {
      {"shape = \"torus\"\nsize_mm=[1]\nmass_kg=0.1\nfriction=1", "shape"},
      {"shape = \"box\"\nsize_mm=[40, 40]\nmass_kg=0.1\nfriction=1", "size_mm"},
      {"shape = \"box\"\nsize_mm=[40, 40, 40]\nmass_kg=-1\nfriction=1", "mass_kg"},
      {"shape = \"box\"\nsize_mm=[40, 40, 40]\nmass_kg=0.1\n", "friction"},
      {"shape = \"box\"\nsize_mm=[40, 40, 40]\nmass_kg=0.1\nfriction=1\ncolour=2", "colour"},
      {"shape = \"prism\"\nsize_mm=[20]\nvertices_mm=[[0,0],[10,0]]\nmass_kg=0.1\nfriction=1", "vertices_mm"},
      {"shape = \"prism\"\nsize_mm=[20]\nvertices_mm=[[20,0],[0,20],[-20,0],[0,-20],[1,1]]\nmass_kg=0.1\nfriction=1",
       "vertices_mm"},
      {"shape = \"sphere\"\nsize_mm=[\"big\"]\nmass_kg=0.1\nfriction=1", "size_mm"},
  };
  for (const auto& [text, key] : cases) {
    try {
      parse_object_toml(text, "bad.toml");
      FAIL() << text;
    } catch (const ConfigError& e) {
      EXPECT_NE(std::string(e.what()).find(std::string("'") + key + "'"), std::string::npos) << e.what();
    }
  }
  EXPECT_THROW(load_object("no_such_object"), ConfigError);
  EXPECT_THROW(parse_object_toml("shape = = 3", "x.toml"), ConfigError);
}
