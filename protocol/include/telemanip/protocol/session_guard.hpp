#pragma once
// Replay protection per peer session. A datagram is accepted only if its sequence is newer
// than the newest accepted one of the current session. A datagram from another session is
// adopted (a restarted peer coming back) when it is newer than the current session by the
// peer's own send clock, or when the current session has been silent for adopt_after_silence;
// sessions once replaced are never adopted again, so replaying an old capture cannot pull the
// receiver back onto it.
#include <array>
#include <cstdint>

#include "telemanip/protocol/codec.hpp"
#include "telemanip/protocol/messages.hpp"

namespace telemanip::protocol {

class SessionGuard {
 public:
  enum class Verdict { kAccepted, kAdoptedNewSession, kReplay, kRetiredSession, kStaleSession };

  explicit SessionGuard(std::int64_t adopt_after_silence_ns = 1'000'000'000)
      : adopt_after_silence_ns_(adopt_after_silence_ns) {}

  // now_ns is the receiver's clock, used only for the silence rule.
  Verdict check_and_accept(const Header& h, std::int64_t now_ns);

  std::uint64_t session_id() const { return session_id_; }
  std::uint64_t newest_sequence() const { return newest_sequence_; }
  std::uint64_t sessions_adopted() const { return sessions_adopted_; }

 private:
  bool is_retired(std::uint64_t id) const;

  std::int64_t adopt_after_silence_ns_;
  std::uint64_t session_id_ = 0;  // 0 = none yet
  std::uint64_t newest_sequence_ = 0;
  std::int64_t newest_send_time_ns_ = 0;
  std::int64_t last_accept_ns_ = 0;
  std::uint64_t sessions_adopted_ = 0;
  std::array<std::uint64_t, 16> retired_{};
  std::size_t retired_next_ = 0;
};

}  // namespace telemanip::protocol
