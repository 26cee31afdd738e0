#include "telemanip/devices/sdh2/sdh2_hand.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <numbers>

namespace telemanip::devices {

using namespace sdh2;

namespace {
constexpr double kDegPerRad = 180.0 / std::numbers::pi;

// What an encoder may step beyond the firmware's velocity limits between two readings [deg].
constexpr double kAngleSlack_deg = 1.0;
// An axis within this of its target follows it closely (the grip's offset into the object is
// about 1 deg at 5 N on the SDH2's servo; a target in motion leads by under a degree per cycle).
constexpr double kGripOffsetMax_deg = 3.0;
constexpr double kGripOffsetSmoothing = 0.03;  // per exchange cycle (~31 ms): ~1 s
constexpr double kProgress_deg = 0.1;          // per cycle: an axis this much nearer its target is moving

void sleep_s(double s) {
  std::this_thread::sleep_for(std::chrono::duration<double>(s));
}

// Encoders may read slightly out of range: clip before sending an angle back (SDHLib).
double clip_to_range(int axis, double deg) {
  return axis == 0 ? std::clamp(deg, 0.0, 90.0) : std::clamp(deg, -90.0, 90.0);
}
}  // namespace

Sdh2Hand::Sdh2Hand(const Sdh2HandConfig& cfg, Clock& clock) : cfg_(cfg), clock_(clock), dsa_(cfg, clock) {
  const char* trace = std::getenv("TELEMANIP_SDH2_TRACE");
  trace_ = trace && trace[0] == '1';
  targets_.publish(Targets{});
  measured_.publish(Measured{});
}

Sdh2Hand::~Sdh2Hand() {
  deactivate();
}

HandStatus Sdh2Hand::configure(double) {
  return HandStatus::kOk;
}

HandStatus Sdh2Hand::activate() {
  if (active_) return HandStatus::kOk;
  stop_ = false;
  dsa_.start();
  thread_ = std::thread([this] { run(); });
  active_ = true;
  // Start-up only: wait for the hand's first measured angles and the tared pads.
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(cfg_.boot_wait_s + 3.0);
  while (std::chrono::steady_clock::now() < end && !(ever_armed_ && measured_.read().sequence > 0)) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  if (!(measured_.read().sequence > 0)) return HandStatus::kFault;  // start_error() says why
  std::string why;
  const double left_s = std::chrono::duration<double>(end - std::chrono::steady_clock::now()).count();
  if (!dsa_.wait_ready(std::max(left_s, 0.0), why)) {
    start_error_ = dsa_.start_error();
    return HandStatus::kFault;
  }
  return HandStatus::kOk;
}

HandStatus Sdh2Hand::deactivate() {
  if (!active_) return HandStatus::kOk;
  stop_ = true;
  if (thread_.joinable()) thread_.join();
  dsa_.stop();
  active_ = false;
  return HandStatus::kOk;
}

HandStatus Sdh2Hand::set_joint_targets(const HandJoints& q_d) {
  Targets t;
  t.q = q_d;
  t.sequence = ++posted_;
  t.frame_arrival_ns = decided_frame_arrival_ns_;
  t.posted_ns = clock_.now_ns();
  targets_.publish(t);
  return health_.state() == LineState::kOk ? HandStatus::kOk : HandStatus::kFault;
}

HandStatus Sdh2Hand::read_joints(HandJoints& q) {
  const Measured m = measured_.read();
  q = m.q;
  const Targets t = targets_.read();
  if (m.in_effect_sequence > 0 && t.sequence > m.in_effect_sequence) {
    for (int f = 0; f < 2; ++f) {
      q[f].proximal_rad += t.q[f].proximal_rad - m.in_effect[f].proximal_rad;
      q[f].distal_rad += t.q[f].distal_rad - m.in_effect[f].distal_rad;
    }
  }
  return health_.state() == LineState::kOk ? HandStatus::kOk : HandStatus::kFault;
}

HandStatus Sdh2Hand::read_tactile(TactileFrame& left, TactileFrame& right) {
  const TactilePair p = dsa_.newest();
  left = p.pad[0];
  right = p.pad[1];
  decided_frame_arrival_ns_ = p.arrival_ns;
  return dsa_.health().state() == LineState::kOk ? HandStatus::kOk : HandStatus::kFault;
}

bool Sdh2Hand::held_targets(HandJoints& q_d) const {
  // Only a re-arm that no posted target has followed yet (this fault's own): after a fault of
  // the pads alone the hand holds the control side's last setpoint.
  const Rearmed r = rearmed_.read();
  if (!r.valid || targets_.read().sequence != r.posted_before) return false;
  q_d = r.q;
  return true;
}

HandStatus Sdh2Hand::cycle(std::int64_t) {
  return fault().active ? HandStatus::kFault : HandStatus::kOk;
}

std::string Sdh2Hand::name() const {
  return "SDH2 on " + cfg_.sdh2_port + " + DSACON32m on " + cfg_.dsa_port;
}

HandFault Sdh2Hand::fault() const {
  HandFault f;
  f.faults = counters_.faults + dsa_.counters().faults;
  f.rearms = counters_.rearms;
  if (health_.state() != LineState::kOk) {
    f.active = true;
    f.reason = health_.reason();
  } else if (dsa_.health().state() != LineState::kOk) {
    f.active = true;
    f.reason = dsa_.health().reason();
  }
  return f;
}

JsonObject Sdh2Hand::summary() const {
  const LatencyHistogram lat = frame_to_targets();
  const auto& c = counters_;
  const auto& d = dsa_.counters();
  JsonObject sdh2;
  sdh2.add("cycles", c.cycles.load())
      .add("timeouts", c.timeouts.load())
      .add("firmware_errors", c.firmware_errors.load())
      .add("malformed_replies", c.malformed.load())
      .add("resyncs", c.resyncs.load())
      .add("faults", c.faults.load())
      .add("rearms", c.rearms.load())
      .add("connects", c.connects.load())
      .add("behind_cycles", c.behind_cycles.load())
      .add("max_lead_beyond_grip_deg", max_lead_deg_.load());
  JsonObject dsa;
  dsa.add("frames", d.frames.load())
      .add("crc_errors", d.crc_errors.load())
      .add("frame_errors", d.frame_errors.load())
      .add("oversize_headers", d.oversize.load())
      .add("skipped_bytes", d.skipped_bytes.load())
      .add("faults", d.faults.load())
      .add("reopens", d.reopens.load())
      .add("clock_restarts", d.clock_restarts.load());
  JsonObject o;
  o.add("sdh2", sdh2).add("dsa", dsa);
  o.add("frame_to_targets_samples", lat.count())
      .add("frame_to_targets_p50_ms", lat.count() ? lat.percentile_us(0.5) * 1e-3 : NAN)
      .add("frame_to_targets_p99_ms", lat.count() ? lat.percentile_us(0.99) * 1e-3 : NAN);
  return o;
}

LatencyHistogram Sdh2Hand::frame_to_targets() const {
  std::lock_guard lock(latency_mutex_);
  return latency_;
}

AxisValues Sdh2Hand::axes_from(const HandJoints& q) const {
  AxisValues a = hold_;
  a[0] = cfg_.base_deg;
  for (int f = 0; f < 2; ++f) {
    const double v[2] = {q[f].proximal_rad, q[f].distal_rad};
    for (int j = 0; j < 2; ++j) {
      const int axis = cfg_.pinch[f].axes[j];
      a[axis] = clip_to_range(axis, cfg_.pinch[f].sign[j] * v[j] * kDegPerRad);
    }
  }
  return a;
}

HandJoints Sdh2Hand::joints_from(const AxisValues& deg) const {
  HandJoints q{};
  for (int f = 0; f < 2; ++f) {
    q[f].proximal_rad = cfg_.pinch[f].sign[0] * deg[cfg_.pinch[f].axes[0]] / kDegPerRad;
    q[f].distal_rad = cfg_.pinch[f].sign[1] * deg[cfg_.pinch[f].axes[1]] / kDegPerRad;
  }
  return q;
}

void Sdh2Hand::fault(const char* reason) {
  if (health_.state() != LineState::kFault) ++counters_.faults;
  health_.set(LineState::kFault, reason);
  armed_ = false;
  line_.reset();
}

void Sdh2Hand::resync() {
  ++counters_.resyncs;
  if (!line_) return;
  line_->write_all(std::string_view(" \r\n"), 100);  // ends a half-sent command
  // A reply may be partly received on Linux: drop what is in flight, then start clean.
  std::uint8_t buf[256];
  const std::int64_t end = clock_.now_ns() + 30'000'000;
  while (line_ && clock_.now_ns() < end) {
    if (line_->read_some(buf, 10) < 0) break;
  }
  lines_.reset();
}

bool Sdh2Hand::exchange(std::string_view command, const char* text, std::size_t len, Reply& reply) {
  if (!line_ || !line_->write_all(std::string_view(text, len), static_cast<int>(cfg_.reply_timeout_ms))) {
    fault("hand: the SDH2 line closed");
    return false;
  }
  if (trace_) std::fprintf(stderr, "sdh2 > %.*s", static_cast<int>(len), text);
  const std::int64_t end = clock_.now_ns() + s_to_ns(cfg_.reply_timeout_ms * 1e-3);
  bool done = false, ok = false;
  while (!done && line_) {
    const std::int64_t left_ns = end - clock_.now_ns();
    if (left_ns <= 0) break;
    std::uint8_t buf[256];
    const long n = line_->read_some(buf, static_cast<int>(std::max<std::int64_t>(1, left_ns / 1'000'000)));
    if (n < 0) {
      fault("hand: the SDH2 line closed");
      return false;
    }
    lines_.feed(std::span<const char>(reinterpret_cast<const char*>(buf), static_cast<std::size_t>(n)),
                [&](std::string_view l, bool overlong) {
                  if (done) return;  // a second line in the same read: left for the resync
                  if (overlong) {
                    ++counters_.malformed;
                    return;
                  }
                  if (trace_) std::fprintf(stderr, "sdh2 < %.*s\n", static_cast<int>(l.size()), l.data());
                  reply = parse_reply(l, command);
                  switch (reply.kind) {
                    case ReplyKind::kDebug:
                    case ReplyKind::kMismatch:  // a late reply to an earlier command: skip it
                      return;
                    case ReplyKind::kValues:
                      done = ok = true;
                      return;
                    case ReplyKind::kError:
                      ++counters_.firmware_errors;
                      done = true;
                      return;
                    case ReplyKind::kMalformed:
                      ++counters_.malformed;
                      done = true;
                      return;
                  }
                });
  }
  if (!done) {
    if (trace_) std::fprintf(stderr, "sdh2 : no reply within %.0f ms\n", cfg_.reply_timeout_ms);
    ++counters_.timeouts;
    resync();
  }
  return ok;
}

bool Sdh2Hand::exchange_query(std::string_view command, Reply& reply) {
  char line[64];
  const std::size_t n = format_query(command, line);
  return exchange(command, line, n, reply);
}

bool Sdh2Hand::exchange_set(std::string_view command, const AxisValues& values, Reply& reply) {
  char line[160];
  const std::size_t n = format_set_all(command, values, line);
  return exchange(command, line, n, reply);
}

bool Sdh2Hand::connect() {
  std::string why;
  line_ = open_byte_stream(cfg_.sdh2_port, why);
  if (!line_) {
    start_error_ = "hand: cannot open the SDH2 line";
    return false;
  }
  ++counters_.connects;
  lines_.reset();
  // End a half-sent command, read what the hand has queued (its boot text on TCP) for 100 ms.
  line_->write_all(std::string_view(" \r\n"), 100);
  std::uint8_t buf[512];
  const std::int64_t end = clock_.now_ns() + 100'000'000;
  while (line_ && clock_.now_ns() < end) line_->read_some(buf, 10);
  if (!line_) return false;
  // "ver" has its own, longer timeout (1 s): the first exchange after power-up.
  bool ok = false;
  for (int attempt = 0; attempt < 3 && !ok && line_; ++attempt) {
    char line[16];
    const std::size_t n = format_query("ver", line);
    if (!line_->write_all(std::string_view(line, n))) break;
    // VER=0.0.3.3 is not a list of numbers: any reply echoing VER counts.
    const std::int64_t vend = clock_.now_ns() + 1'000'000'000;
    while (!ok && line_ && clock_.now_ns() < vend) {
      const long k = line_->read_some(buf, 20);
      if (k < 0) break;
      lines_.feed(std::span<const char>(reinterpret_cast<const char*>(buf), static_cast<std::size_t>(k)),
                  [&](std::string_view l, bool) { ok = ok || l.rfind("VER=", 0) == 0; });
    }
  }
  if (!ok) {
    start_error_ = "hand: the SDH2 does not answer 'ver'";
    line_.reset();
    return false;
  }
  return rearm();
}

// The hand's own held targets are kept where it kept its power: on a position servo (and on the
// real hand's current-limited grip) the grip force is the target's offset into the object, so
// taking the actual angles as targets would let go of it. Where the motors were off there is
// no grip to keep: the actual angles become the targets and the currents ramp up from a tenth.
bool Sdh2Hand::rearm() {
  Reply r;
  if (!exchange_query("pos", r) || r.count != kAxes) {
    start_error_ = "hand: the SDH2 does not report its angles";
    return false;
  }
  AxisValues actual{};
  for (int a = 0; a < kAxes; ++a) actual[a] = clip_to_range(a, r.values[a]);
  if (!ever_armed_) hold_ = actual;  // the axes outside the pinch stay where they were found
  // A query that failed (a noisy line) is asked again; it never decides the grip: only a hand
  // that reports its motors off re-arms from its actual angles.
  const auto ask = [&](std::string_view what) {
    for (int attempt = 0; attempt < 5; ++attempt) {
      if (exchange_query(what, r) && r.count == kAxes) return true;
      if (!line_) return false;
    }
    return false;
  };
  if (!ask("power")) {
    start_error_ = "hand: the SDH2 does not report its motors' power";
    return false;
  }
  bool powered = true;
  for (const int axis : cfg_.pinch_axes()) powered = powered && r.values[axis] > 0.0;
  AxisValues target = actual;
  if (powered) {
    if (!ask("p")) {
      start_error_ = "hand: the SDH2 does not report its targets";
      return false;
    }
    for (int a = 0; a < kAxes; ++a) target[a] = clip_to_range(a, r.values[a]);
  }
  if (stuck_) {
    // The setpoint ran on while an axis stood still: keep the grip the axes had when they
    // last followed, from where they are now, so nothing lunges once the motor moves again.
    for (const int axis : cfg_.pinch_axes()) target[axis] = clip_to_range(axis, actual[axis] + following_offset_[axis]);
    stuck_ = false;
  }
  // Switching the mode resets the targets to 0 (fw >= 0.0.2.7): switch only if needed, and
  // set the targets right after, before any move.
  if (!exchange_query("con", r) || r.count != 1 || r.values[0] != 0.0) {
    char line[32];
    const auto n = static_cast<std::size_t>(std::snprintf(line, sizeof line, "con=0\r\n"));
    exchange("con", line, n, r);
  }
  if (!exchange_set("p", target, r) || !exchange_set("v", cfg_.velocity_deg_s, r)) {
    start_error_ = "hand: the SDH2 refused the re-arm targets";
    return false;
  }
  const int steps = powered ? 1 : 5;
  for (int k = 1; k <= steps; ++k) {
    AxisValues ilim{};
    for (int a = 0; a < kAxes; ++a) ilim[a] = cfg_.current_limit_a[a] * (powered ? 1.0 : 0.1 + 0.9 * k / steps);
    if (!exchange_set("ilim", ilim, r)) return false;
    if (k == 1) {
      AxisValues on{};
      on.fill(1.0);
      if (!powered && !exchange_set("power", on, r)) return false;
      exchange_query("m", r);  // hold the targets under power
    }
    if (!powered) sleep_s(cfg_.current_ramp_s / steps);
  }
  if (!exchange_set("igrip", cfg_.grip_current_a, r) || !exchange_set("ihold", cfg_.hold_current_a, r)) return false;
  last_actual_ = actual;
  last_actual_ns_ = clock_.now_ns();
  held_target_ = target;
  sent_target_ = target;
  sent_target_sequence_ = 0;
  followed_sequence_ = targets_.read().sequence;  // targets posted before now are stale
  rearmed_.publish({joints_from(target), followed_sequence_, true});
  not_following_since_ns_ = -1;
  behind_.store(false, std::memory_order_relaxed);  // the targets are where the axes hold now
  failures_ = 0;
  armed_ = true;
  if (ever_armed_) ++counters_.rearms;
  ever_armed_ = true;
  Measured m;
  m.q = joints_from(actual);
  m.stamp_ns = clock_.now_ns();
  m.sequence = measured_.read().sequence + 1;
  measured_.publish(m);
  health_.set(LineState::kOk, "");
  return true;
}

// The pinch is behind when its targets turn it further than its axes do: the half-difference
// of the two fingers' leads beyond their grips (proximal with proximal, distal with distal;
// the turn moves one finger in and the other out) exceeds behind_deg. Their half-sum, both
// fingers pressing deeper, is a squeeze: raising the force leads the axes on purpose (the
// object does not let them follow), and is never "behind". A pinch axis does not follow when
// its lead (behind, or beyond follow_error_deg) came no nearer in the last cycle (a long move
// in progress follows) for follow_time_s.
bool Sdh2Hand::check_following(const AxisValues& target, const AxisValues& actual, const AxisValues& previous,
                               std::array<bool, kAxes>& behind) {
  bool standing = false, any_behind = false;
  for (int j = 0; j < 2; ++j) {
    double lead[2], progress[2];
    int axis[2];
    for (int f = 0; f < 2; ++f) {
      axis[f] = cfg_.pinch[f].axes[j];
      const double sign = cfg_.pinch[f].sign[j];
      // In the joints' frame (+: toward the other finger), so that a squeeze has one sign.
      lead[f] = sign * (target[axis[f]] - (actual[axis[f]] + following_offset_[axis[f]]));
      progress[f] = sign * (actual[axis[f]] - previous[axis[f]]) * (lead[f] > 0.0 ? 1.0 : -1.0);
    }
    const double turn_lead = 0.5 * (lead[0] - lead[1]);
    if (std::abs(turn_lead) > max_lead_deg_.load(std::memory_order_relaxed))
      max_lead_deg_.store(std::abs(turn_lead), std::memory_order_relaxed);
    const bool pair_behind = std::abs(turn_lead) > cfg_.behind_deg;
    any_behind = any_behind || pair_behind;
    for (int f = 0; f < 2; ++f) {
      behind[axis[f]] = pair_behind;
      const bool leading =
          std::abs(lead[f]) > cfg_.follow_error_deg || (pair_behind && std::abs(lead[f]) > 0.5 * cfg_.behind_deg);
      if (leading && progress[f] < kProgress_deg) standing = true;
    }
  }
  behind_.store(any_behind, std::memory_order_relaxed);
  if (any_behind) ++counters_.behind_cycles;
  const std::int64_t now = clock_.now_ns();
  if (!standing) {
    not_following_since_ns_ = -1;
    return true;
  }
  if (not_following_since_ns_ < 0) not_following_since_ns_ = now;
  return now - not_following_since_ns_ < s_to_ns(cfg_.follow_time_s);
}

// One exchange cycle: targets out and actual angles back, the move, the velocities.
bool Sdh2Hand::cycle_once() {
  const Targets t = targets_.read();
  const bool fresh = t.sequence > followed_sequence_;
  const AxisValues target = fresh ? axes_from(t.q) : held_target_;
  Reply r;
  const bool sent_new = fresh && t.sequence != last_sent_sequence_;
  // tpap answers with the angles read as it takes the new targets: they are the result of
  // the targets sent one cycle ago (and moved since that cycle's m).
  const AxisValues in_effect = sent_target_;
  const std::uint64_t in_effect_sequence = sent_target_sequence_;
  // On the wire a pinch axis's target stays within follow_error_deg of where its grip would be
  // from the last actual angle: a stuck motor, freed, moves at most that far, and a long move
  // goes in steps the axis keeps up with. (The control side's target is kept for the follow
  // check and the joints' lag compensation.)
  AxisValues wire = target;
  for (const int axis : cfg_.pinch_axes()) {
    const double grip = last_actual_[axis] + following_offset_[axis];
    wire[axis] = std::clamp(target[axis], grip - cfg_.follow_error_deg, grip + cfg_.follow_error_deg);
  }
  if (!exchange_set("tpap", wire, r) || r.count != kAxes) return false;
  const std::int64_t sent_ns = clock_.now_ns();
  if (sent_new && t.frame_arrival_ns > 0) {
    std::lock_guard lock(latency_mutex_);
    latency_.record(sent_ns - t.frame_arrival_ns);
  }
  if (sent_new) {
    post_to_send_ns_ += 0.125 * (static_cast<double>(sent_ns - t.posted_ns) - post_to_send_ns_);
    if (last_cycle_ns_ > 0) cycle_ns_ += 0.125 * (static_cast<double>(sent_ns - last_cycle_ns_) - cycle_ns_);
    actuation_lag_ns_.store(static_cast<std::int64_t>(post_to_send_ns_ + cycle_ns_), std::memory_order_relaxed);
  }
  last_cycle_ns_ = sent_ns;
  last_sent_sequence_ = t.sequence;
  AxisValues actual{};
  for (int a = 0; a < kAxes; ++a) actual[a] = r.values[a];
  // The ASCII protocol has no checksum: a byte that a noisy line turned into a digit parses.
  // An angle that moved faster than the axis can is such a reply, not a measurement.
  const double dt_s = ns_to_s(sent_ns - last_actual_ns_);
  for (int a = 0; a < kAxes; ++a) {
    if (std::abs(actual[a] - last_actual_[a]) > kVelocityLimit_deg_s[a] * dt_s + kAngleSlack_deg) {
      ++counters_.malformed;
      return false;
    }
  }
  last_actual_ns_ = sent_ns;
  if (!exchange_query("m", r)) return false;
  sent_target_ = target;
  sent_target_sequence_ = fresh ? t.sequence : 0;
  AxisValues vel{};
  if (exchange_query("vel", r) && r.count == kAxes) {
    for (int a = 0; a < kAxes; ++a) vel[a] = r.values[a];
  }
  const AxisValues previous = last_actual_;
  last_actual_ = actual;
  Measured m;
  m.q = joints_from(actual);
  m.qdot = joints_from(vel);
  m.in_effect = joints_from(in_effect);
  m.in_effect_sequence = in_effect_sequence;
  m.stamp_ns = clock_.now_ns();
  m.sequence = measured_.read().sequence + 1;
  measured_.publish(m);
  ++counters_.cycles;
  std::array<bool, kAxes> behind{};
  if (!check_following(target, actual, previous, behind)) {
    stuck_ = true;
    fault("hand: a pinch axis does not follow its target");
    return false;
  }
  for (const int axis : cfg_.pinch_axes()) {
    // Smoothed over ~1 s of cycles: a grip is steady. Not while the axis is behind: a motor
    // that stands still while its target runs on would teach its runaway as the grip, and
    // the re-arm would put the targets there.
    const double offset = target[axis] - actual[axis];
    if (!behind[axis] && std::abs(offset) <= kGripOffsetMax_deg)
      following_offset_[axis] += kGripOffsetSmoothing * (offset - following_offset_[axis]);
  }
  return true;
}

void Sdh2Hand::run() {
  while (!stop_) {
    try {
      if (!line_ || !armed_) {
        if (!line_ && !connect()) {
          line_.reset();
          if (ever_armed_ && health_.state() != LineState::kFault) fault("hand: cannot reconnect to the SDH2");
          sleep_s(cfg_.reconnect_period_s);
          continue;
        }
        if (line_ && !armed_ && !rearm()) {
          fault("hand: the SDH2 did not re-arm");
          sleep_s(cfg_.reconnect_period_s);
          continue;
        }
      }
      if (cycle_once()) {
        failures_ = 0;
      } else if (line_ && ++failures_ >= cfg_.failures_to_fault) {
        fault("hand: the SDH2 stopped answering");
      }
    } catch (...) {
      fault("hand: internal error in the SDH2 thread");
    }
  }
  // Leave the motors powered and the fingers where they are: power=0 would drop the object.
  line_.reset();
}

}  // namespace telemanip::devices
