#pragma once
// Test double at the hand seam: forwards every call to a real driver (the MuJoCo hand) and
// returns kFault from the calls a test switches off, recording how often each was made.
#include <array>
#include <string>

#include "telemanip/remote/hand_driver.hpp"

namespace telemanip::test {

class FaultInjectingHand final : public remote::HandDriver {
 public:
  explicit FaultInjectingHand(remote::HandDriver& real) : real_(real) {}

  bool fail_tactile = false, fail_joints = false, fail_targets = false, fail_cycle = false;
  bool blank_right_pad = false;     // the right pad reads nothing (it lost the object)
  bool freeze_tactile = false;      // the same frame (same sequence) comes back every time
  std::int64_t tactile_age_ns = 0;  // frames are stamped this much older than they are
  bool latched_fault = false;       // fault() reports a latched fault
  int fault_queries = 0;
  int target_writes = 0, target_writes_refused = 0;

  remote::HandStatus configure(double dt) override { return real_.configure(dt); }
  remote::HandStatus activate() override { return real_.activate(); }
  remote::HandStatus deactivate() override { return real_.deactivate(); }
  remote::HandStatus set_joint_targets(const remote::HandJoints& q_d) override {
    ++target_writes;
    if (fail_targets) {
      ++target_writes_refused;
      return remote::HandStatus::kFault;
    }
    return real_.set_joint_targets(q_d);
  }
  remote::HandStatus read_joints(remote::HandJoints& q) override {
    return fail_joints ? remote::HandStatus::kFault : real_.read_joints(q);
  }
  remote::HandStatus read_tactile(remote::TactileFrame& l, remote::TactileFrame& r) override {
    if (fail_tactile) return remote::HandStatus::kFault;
    if (freeze_tactile && frozen_[0].sequence > 0) {
      l = frozen_[0];
      r = frozen_[1];
      return remote::HandStatus::kOk;
    }
    const auto s = real_.read_tactile(l, r);
    l.stamp_ns -= tactile_age_ns;
    r.stamp_ns -= tactile_age_ns;
    frozen_ = {l, r};
    if (blank_right_pad) r.raw.fill(0);
    return s;
  }
  remote::HandStatus cycle(std::int64_t now_ns) override {
    const auto s = real_.cycle(now_ns);
    return fail_cycle ? remote::HandStatus::kFault : s;
  }
  std::string name() const override { return "fault-injecting " + real_.name(); }
  remote::HandFault fault() const override {
    remote::HandFault f;
    f.active = latched_fault;
    f.reason = latched_fault ? "test: cable pulled" : "";
    return f;
  }

 private:
  remote::HandDriver& real_;
  std::array<remote::TactileFrame, 2> frozen_{};
};

}  // namespace telemanip::test
