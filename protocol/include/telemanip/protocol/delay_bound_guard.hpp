#pragma once
// The delay bound that condition (3) assumes, enforced at the receiver without synchronised
// clocks. For each authenticated datagram, offset = receive time - the peer's send time is the
// clocks' offset plus this datagram's delay. The smallest offset of the session (its floor) is
// the offset plus the smallest delay seen; a datagram whose offset exceeds the floor by more
// than the bound (T^l for commands, T^r for feedback) was delayed more than the controller was
// designed for: it is refused as too late, and counts as lost.
//
// The floor rises by drift_ppm of elapsed receive time when nothing lower comes (never above
// the newest offset it accepts), so two clocks that drift apart (a receiver's clock gaining
// 100 ppm adds 0.36 s of apparent delay per hour) cause no refusals; it falls at once to any
// lower offset. What it cannot see: a delay that was there from the session's first datagram
// on (it is in the floor), and a delay that grows slower than drift_ppm. Pure: no clock, no
// allocation; the session's first datagram starts the floor.
//
// The round trip check (feedback only: its echo fields give receive - the echoed command's
// send - the remote's hold, on the receiver's own clock alone). A datagram's one-way delay is
// at most its round trip, so (1) a datagram whose round trip is within the bound is within it,
// whatever the floor says, and (2) offset - round trip is a lower bound of the true floor: a
// floor below it (left behind by clocks drifting apart faster than drift_ppm) is raised to it,
// which holds the excess to at most this datagram's delay plus the other direction's smallest
// delay. A datagram really held back keeps its old echo, so its round trip is at least its
// delay and the check never lets it through. Commands carry no echo: the remote has the floor
// and the drift allowance only.
#include <cstdint>

namespace telemanip::protocol {

class DelayBoundGuard {
 public:
  // bound_s <= 0: off (every datagram passes).
  explicit DelayBoundGuard(double bound_s = 0.0, double drift_ppm = 200.0);

  // A new session: the next datagram starts the floor again.
  void restart() { have_floor_ = false; }
  // True when the datagram sent at send_ns [peer clock] and received at receive_ns [own
  // clock] is within the bound; false (too late) otherwise. Only accepted datagrams move the
  // floor, but for the round trip check. round_trip_ns: the datagram's round trip [ns] where
  // it carries one, else -1.
  bool accept(std::int64_t send_ns, std::int64_t receive_ns, std::int64_t round_trip_ns = -1);

  bool enabled() const { return bound_ns_ > 0; }
  // How far the last datagram's offset was above the floor [ns] (0 at a new floor).
  std::int64_t last_excess_ns() const { return last_excess_ns_; }
  std::int64_t largest_accepted_excess_ns() const { return largest_accepted_excess_ns_; }
  // How often the round trip check raised the floor.
  std::uint64_t floor_rebased() const { return floor_rebased_; }

 private:
  std::int64_t bound_ns_;
  double drift_per_ns_;
  bool have_floor_ = false;
  std::int64_t floor_ns_ = 0;     // offset floor [ns]
  std::int64_t floor_at_ns_ = 0;  // the receive time the floor was set at
  std::int64_t last_excess_ns_ = 0;
  std::int64_t largest_accepted_excess_ns_ = 0;
  std::uint64_t floor_rebased_ = 0;
};

}  // namespace telemanip::protocol
