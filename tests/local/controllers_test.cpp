// The schemes behind --controller, each on known inputs: the factory, pd-damping's law and
// its condition, the model-mediated range and its wall.
#include <gtest/gtest.h>

#include <cmath>

#include "telemanip/local/model_mediated_controller.hpp"
#include "telemanip/local/pd_controller.hpp"
#include "telemanip/local/pd_damping_controller.hpp"

using namespace telemanip::local;

namespace {
constexpr double kTick_s = 0.001;

ControllerParams with_kind(ControllerKind k) {
  ControllerParams p;
  p.kind = k;
  return p;
}
}  // namespace

TEST(Controllers, NamesRoundTripAndTheFactoryBuildsEachKind) {
  for (std::size_t i = 0; i < kControllerNames.size(); ++i) {
    const auto k = static_cast<ControllerKind>(i);
    ASSERT_EQ(parse_controller_kind(to_string(k)), k);
    EXPECT_EQ(make_controller(with_kind(k))->kind(), k);
  }
  EXPECT_FALSE(parse_controller_kind("wave-of-hands").has_value());
}

TEST(Controllers, PdDampingIsSpringTowardGammaRMinusDampingOnGammaLRate) {
  auto p = with_kind(ControllerKind::kPdDamping);
  p.wall_stiffness = 0.0;
  p.max_device_torque_nm = 100.0;
  auto c = make_controller(p);
  ControllerInput in;
  in.q_l_rad = 0.25;  // gamma^l = 0.1
  in.gamma_r_rad = 0.0;
  ControllerOutput out;
  for (int i = 0; i < 200; ++i) out = c->step(in, kTick_s);  // at rest: the rate filter settles at 0
  EXPECT_NEAR(out.tau_l, -p.pdd_k_nm_per_rad * 0.1, 1e-9);
  EXPECT_NEAR(out.tau_device_nm, p.fk_scale * out.tau_l, 1e-12);
  // Moving at a constant 1 rad/s of q: the damping adds -B fk_scale * 1 once the filter settles.
  for (int i = 0; i < 500; ++i) {
    in.q_l_rad += kTick_s;
    out = c->step(in, kTick_s);
  }
  const double gamma_l = p.fk_scale * in.q_l_rad;
  EXPECT_NEAR(out.tau_l, -p.pdd_k_nm_per_rad * gamma_l - p.pdd_b_nms_per_rad * p.fk_scale, 1e-3);
}

TEST(Controllers, NunoConditionIsTheSymmetricFormAndTheDefaultsKeepAFactorTwo) {
  const ControllerParams p;
  const auto n = check_nuno_condition(p.pdd_k_nm_per_rad, p.pdd_b_nms_per_rad, 0.65, 0.65);
  EXPECT_TRUE(n.ok);
  EXPECT_NEAR(n.required_b, 0.5 * p.pdd_k_nm_per_rad * std::sqrt(2 * 0.65 * 0.65), 1e-12);
  EXPECT_NEAR(p.pdd_b_nms_per_rad / n.required_b, 2.0, 1e-12);
  EXPECT_FALSE(check_nuno_condition(p.pdd_k_nm_per_rad, p.pdd_b_nms_per_rad, 1.5, 1.5).ok);
}

TEST(Controllers, TheRangeModelLearnsEachEndFromBAndWidensWhereTheRemoteWent) {
  ReachableRangeModel m;
  EXPECT_EQ(m.torque(5.0, 10.0), 0.0);  // nothing learned: free everywhere
  m.update(true, +1.0, 0.40, 0.30);     // refused a positive rotation at gamma^r = 0.3
  EXPECT_EQ(m.upper_rad(), 0.30);
  EXPECT_TRUE(std::isinf(m.lower_rad()));
  m.update(true, 0.0, -0.5, -0.2);  // no direction reported: gamma^l below gamma^r -> lower end
  EXPECT_EQ(m.lower_rad(), -0.2);
  EXPECT_NEAR(m.torque(0.35, 10.0), -0.5, 1e-12);
  EXPECT_NEAR(m.torque(-0.3, 10.0), 1.0, 1e-12);
  EXPECT_EQ(m.torque(0.0, 10.0), 0.0);
  m.update(false, 0.0, 0.36, 0.33);  // the remote got past the upper end: it moves out
  EXPECT_EQ(m.upper_rad(), 0.33);
  m.update(false, 0.0, 0.0, 0.1);  // inside the range: nothing changes
  EXPECT_EQ(m.upper_rad(), 0.33);
  m.update(true, +1.0, 0.2, 0.15);  // the Checker refuses before the learned end: it moves in
  EXPECT_EQ(m.upper_rad(), 0.15);
}

TEST(Controllers, ModelMediatedRendersALearnedWallAtOnceWithoutB) {
  auto p = with_kind(ControllerKind::kModel);
  auto c = make_controller(p);
  ControllerInput in;
  in.q_l_rad = 0.0;
  EXPECT_EQ(c->step(in, kTick_s).tau_device_nm, 0.0);  // free motion: nothing felt
  in.b = true;
  in.b_direction = 1.0;
  in.gamma_r_rad = 0.1;
  in.q_l_rad = 0.3 / p.fk_scale;
  const auto at_wall = c->step(in, kTick_s);
  EXPECT_NEAR(at_wall.tau_wall, -p.wall_stiffness * 0.2, 1e-9);
  // Back inside: B falls, nothing felt; then out again with B = 0 still: the wall is there at
  // once (the pd's WallSpring would wait for the next B, a round trip later).
  in.b = false;
  in.b_direction = 0.0;
  in.q_l_rad = 0.0;
  EXPECT_EQ(c->step(in, kTick_s).tau_l, 0.0);
  in.q_l_rad = 0.2 / p.fk_scale;
  EXPECT_NEAR(c->step(in, kTick_s).tau_l, -p.wall_stiffness * 0.1, 1e-9);
  auto pd = make_controller(with_kind(ControllerKind::kPd));
  pd->step(ControllerInput{}, kTick_s);
  ControllerInput same = in;
  EXPECT_EQ(pd->step(same, kTick_s).tau_wall, 0.0);
}

TEST(Controllers, WaveFeelsTheImpedanceThenTheReturnedWaveAndSendsU) {
  auto p = with_kind(ControllerKind::kWave);
  p.wall_stiffness = 0.0;
  p.max_device_torque_nm = 100.0;
  auto c = make_controller(p);
  EXPECT_EQ(c->port_kind(), telemanip::protocol::PortKind::kWave);
  ControllerInput in;
  for (int i = 0; i < 400; ++i) {  // 1 rad/s of q: gamma^l_dot = 0.4 once the filter settles
    in.q_l_rad += kTick_s;
    c->step(in, kTick_s);
  }
  const double b = p.ports.wave_b_nms_per_rad;
  in.q_l_rad += kTick_s;
  auto out = c->step(in, kTick_s);
  EXPECT_NEAR(out.tau_l, -b * 0.4, 1e-3);  // nothing back yet: a damper of impedance b
  EXPECT_NEAR(out.port_value, std::sqrt(2 * b) * 0.4, 1e-3);
  in.port_value = 0.1;
  in.port_fresh = true;
  in.port_send_ns = 1;
  in.port_receive_ns = 2;
  in.q_l_rad += kTick_s;
  out = c->step(in, kTick_s);
  EXPECT_NEAR(out.tau_l, -(b * 0.4 - std::sqrt(2 * b) * 0.1), 1e-3);
  in.link_ok = false;  // a lost link: the held wave is dropped
  in.port_fresh = false;
  in.q_l_rad += kTick_s;
  EXPECT_NEAR(c->step(in, kTick_s).port_value, std::sqrt(2 * b) * 0.4, 1e-3);
}

TEST(Controllers, TdpaNeverLetsOutMoreEnergyThanTheRemoteSentIn) {
  auto p = with_kind(ControllerKind::kTdpa);
  p.wall_stiffness = 0.0;
  p.max_device_torque_nm = 100.0;
  auto c = make_controller(p);
  EXPECT_EQ(c->port_kind(), telemanip::protocol::PortKind::kEnergy);
  // gamma^r stays ahead of the operator, who moves toward it: the spring does work on the
  // operator (output), which only the remote's input energy may pay for.
  ControllerInput in;
  in.gamma_r_rad = 0.5;
  double budget = 0.0;
  for (int i = 0; i < 2000; ++i) {
    if (i == 1000) {
      budget = 1e-3;
      in.port_value = budget;
      in.port_fresh = true;
    }
    in.q_l_rad += 0.25 * kTick_s;
    const auto out = c->step(in, kTick_s);
    in.port_fresh = false;
    // No energy yet: once the operator moves (the first tick has no rate), the passivity
    // controller takes all of the spring's push.
    if (i > 0 && i < 1000) {
      EXPECT_EQ(out.tau_l, 0.0) << i;
    }
    if (i == 999) {
      EXPECT_EQ(c->port_figures().energy_out_j, 0.0);
    }
  }
  const auto f = c->port_figures();
  EXPECT_LE(f.energy_out_j, budget + 1e-15);
  EXPECT_NEAR(f.energy_out_j, budget, 1e-9);  // what came was used
  EXPECT_GT(f.dissipated_j, 0.0);
  // The operator pushing into the spring is input energy, carried in the command.
  ControllerInput push;
  push.gamma_r_rad = 0.0;
  auto d = make_controller(p);
  telemanip::local::ControllerOutput out;
  for (int i = 0; i < 500; ++i) {
    push.q_l_rad += kTick_s;
    out = d->step(push, kTick_s);
  }
  EXPECT_GT(out.port_value, 0.0);
  EXPECT_NEAR(out.port_value, d->port_figures().energy_in_j, 1e-15);
}

TEST(Controllers, TdpaStartsItsBudgetAgainWhenTheRemoteRestarts) {
  auto p = with_kind(ControllerKind::kTdpa);
  p.wall_stiffness = 0.0;
  p.max_device_torque_nm = 100.0;
  auto c = make_controller(p);
  ControllerInput in;
  in.gamma_r_rad = 0.5;
  in.port_value = 1.0;  // plenty
  in.port_fresh = true;
  for (int i = 0; i < 1000; ++i) {
    in.q_l_rad += 0.25 * kTick_s;
    c->step(in, kTick_s);
    in.port_fresh = false;
  }
  const double used = c->port_figures().energy_out_j;
  ASSERT_GT(used, 1e-4);
  // The remote restarted: its cumulative energy in starts from 0 again; a new budget of half
  // what was used before must still be usable (the old output was the old remote's).
  in.port_value = 0.5 * used;
  in.port_fresh = true;
  double tau = 0.0;
  for (int i = 0; i < 10; ++i) {
    in.q_l_rad += 0.25 * kTick_s;
    tau = c->step(in, kTick_s).tau_l;
    in.port_fresh = false;
  }
  EXPECT_GT(tau, 0.0);  // the spring still pulls toward gamma^r: the new budget pays for it
}
