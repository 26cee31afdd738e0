#pragma once
// Delay, loss and duplication models for one direction of the channel. Each is a pure
// function of the send time and a seeded generator, so virtual-time tests and the runner are
// deterministic, and the same object serves the stations' shim and the delay relay.
//
// Spec strings (the same on command lines, in config files and in the runner):
//   none | constant:delay=S | bounded:min=S,max=S,slew=R[,period=S] | paper
//   trace:file=PATH[,end=loop|hold] | jitter:min=S,max=S
// and on any model: loss=P (Bernoulli), burst=L (Gilbert-Elliott mean burst length, with
// loss=P as the long-run loss rate), dup=P, seed=N, and outage_every=S,outage_for=S (nothing
// gets through during the last outage_for seconds of every outage_every seconds). Times in
// seconds, slew in s/s (< 1).
#include <cstdint>
#include <random>
#include <string>
#include <vector>

namespace telemanip::protocol {

struct ChannelSpec {
  enum class Model { kNone, kConstant, kBounded, kTrace, kJitter };
  Model model = Model::kNone;
  double delay_s = 0.0;   // constant
  double min_s = 0.0;     // bounded, jitter
  double max_s = 0.0;     // bounded, jitter
  double slew = 0.5;      // bounded: |d delay / d t| bound [s/s], < 1 keeps packets in order
  double period_s = 8.0;  // bounded: slowest component period [s]
  std::string trace_file;
  bool trace_loop = true;
  std::vector<std::pair<double, double>> trace;  // (t_s, delay_s), loaded at parse time
  double loss = 0.0;
  double burst = 1.0;  // mean burst length [packets]; 1 = independent losses
  double dup = 0.0;
  double outage_every_s = 0.0;  // 0 = no outages
  double outage_for_s = 0.0;
  std::uint64_t seed = 1;
  bool seed_given = false;
  std::string text;  // the spec as given, for logs
};

// Throws ConfigError with one line naming the bad part.
ChannelSpec parse_channel_spec(const std::string& text);

// The paper's channel: smooth time-varying delay bounded by 0.65 s each way (Fig. 10).
constexpr const char* kPaperDelaySpec = "bounded:min=0.2,max=0.65,slew=0.5,period=8";

struct ChannelDecision {
  int copies = 1;              // 0 = lost, 2 = duplicated
  double delay_s[2] = {0, 0};  // per copy
};

class ChannelModel {
 public:
  explicit ChannelModel(const ChannelSpec& spec, std::uint64_t seed_salt = 0);
  // The delay [s] a datagram sent at t_s gets (jitter draws a new one each call).
  double delay_at(double t_s);
  // Loss, duplication and delay for one datagram sent at t_s. Call in send order.
  ChannelDecision decide(double t_s);
  const ChannelSpec& spec() const { return spec_; }
  // Upper bound of the delay this model can produce [s].
  double max_delay_s() const;

 private:
  double bounded_delay(double t_s) const;
  double trace_delay(double t_s) const;
  double uniform01();

  ChannelSpec spec_;
  std::mt19937_64 rng_;
  // bounded: three sinusoids, amplitudes normalised, frequencies scaled to respect slew.
  double amp_[3] = {0, 0, 0};
  double omega_[3] = {0, 0, 0};
  double phase_[3] = {0, 0, 0};
  bool burst_bad_ = false;  // Gilbert-Elliott state
};

}  // namespace telemanip::protocol
