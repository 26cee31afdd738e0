#pragma once
// Runs the real RemoteStation (MuJoCo hand, tactile pads, Checker, estimator) in virtual time,
// fed through a real link by a scripted gamma^l command, and samples its status every 50 ms.
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "telemanip/common/clock.hpp"
#include "telemanip/protocol/link.hpp"
#include "telemanip/protocol/memory_transport.hpp"
#include "telemanip/remote/remote_assembly.hpp"
#include "telemanip/remote/remote_station.hpp"
#include "telemanip/sim/simulated_remote.hpp"

namespace telemanip::test {

struct RemoteSample {
  double t_s;
  remote::RemoteStatus status;
};

class RemoteHarness {
 public:
  explicit RemoteHarness(const std::string& object, remote::RemoteStationConfig cfg = {},
                         const sim::MujocoHandParams& hand_params = {})
      : parts_(sim::prepare_simulated_remote(sim::load_object(object), cfg, hand_params)),
        auth_(std::nullopt),
        local_link_(auth_, 1, protocol::ChannelModel(protocol::parse_channel_spec("none")), pipe_.a(), false),
        remote_link_(auth_, 2, protocol::ChannelModel(protocol::parse_channel_spec("none")), pipe_.b(), true) {
    station_ = remote::make_remote(parts_, remote_link_, nullptr);
  }

  // Runs until t_end_s with gamma_l(t) commanded every 10 ms (no command while it returns NaN).
  void run_until(double t_end_s, const std::function<double(double)>& gamma_l_of_t) {
    while (now_ns_ <= s_to_ns(t_end_s)) {
      command(gamma_l_of_t);
      remote::step_remote(parts_, *station_, now_ns_);
      if (now_ns_ % (50 * kNsPerMs) == 0) samples.push_back({ns_to_s(now_ns_), station_->status()});
      now_ns_ += kNsPerMs;
    }
  }
  // One servo tick of the station alone (for timing it); commands as run_until does.
  void command(const std::function<double(double)>& gamma_l_of_t) {
    if (now_ns_ % (command_period_ms * kNsPerMs) != 0) return;
    const double g = gamma_l_of_t(ns_to_s(now_ns_));
    if (!std::isnan(g)) {
      protocol::CommandMsg c;
      c.gamma_l_rad = g;
      local_link_.send(c, now_ns_);
    }
    local_link_.service(now_ns_);
  }
  void station_tick() {
    remote::step_remote(parts_, *station_, now_ns_);
    now_ns_ += kNsPerMs;
  }
  // Holds until the grasp is acquired (or t_max), commanding nothing.
  bool acquire(double t_max_s = 10.0) {
    while (station_->status().grasp != protocol::GraspState::kHolding && ns_to_s(now_ns_) < t_max_s) {
      run_until(ns_to_s(now_ns_) + 0.1, [](double) { return NAN; });
    }
    return station_->status().grasp == protocol::GraspState::kHolding;
  }
  double now_s() const { return ns_to_s(now_ns_); }
  // --record's events from now on (before the first tick).
  void record_events(EventQueue& events) { station_->record_events(events); }
  const remote::RemoteStatus& status() const { return station_->status(); }
  sim::MujocoHand& hand() { return static_cast<sim::MujocoHand&>(*parts_.hand); }

  std::vector<RemoteSample> samples;
  std::int64_t command_period_ms = 10;  // how often run_until() commands
  const protocol::LocalLink& local_link() const { return local_link_; }
  const protocol::RemoteLink& remote_link() const { return remote_link_; }

 private:
  remote::RemoteParts parts_;
  protocol::Authenticator auth_;
  protocol::MemoryPipe pipe_;
  protocol::LocalLink local_link_;
  protocol::RemoteLink remote_link_;
  std::unique_ptr<remote::RemoteStation> station_;
  std::int64_t now_ns_ = 0;
};

}  // namespace telemanip::test
