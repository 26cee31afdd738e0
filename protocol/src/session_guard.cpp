#include "telemanip/protocol/session_guard.hpp"

#include <algorithm>

namespace telemanip::protocol {

bool SessionGuard::is_retired(std::uint64_t id) const {
  return std::find(retired_.begin(), retired_.end(), id) != retired_.end();
}

SessionGuard::Verdict SessionGuard::check_and_accept(const Header& h, std::int64_t now_ns) {
  if (h.session_id == session_id_ && session_id_ != 0) {
    if (h.sequence <= newest_sequence_) return Verdict::kReplay;
    newest_sequence_ = h.sequence;
    newest_send_time_ns_ = h.send_time_ns;
    last_accept_ns_ = now_ns;
    return Verdict::kAccepted;
  }
  if (h.session_id == 0 || is_retired(h.session_id)) return Verdict::kRetiredSession;
  const bool first = session_id_ == 0;
  const bool newer_by_peer_clock = h.send_time_ns > newest_send_time_ns_;
  const bool current_silent = now_ns - last_accept_ns_ > adopt_after_silence_ns_;
  if (!first && !newer_by_peer_clock && !current_silent) return Verdict::kStaleSession;
  if (!first) {
    retired_[retired_next_] = session_id_;
    retired_next_ = (retired_next_ + 1) % retired_.size();
  }
  session_id_ = h.session_id;
  newest_sequence_ = h.sequence;
  newest_send_time_ns_ = h.send_time_ns;
  last_accept_ns_ = now_ns;
  ++sessions_adopted_;
  return Verdict::kAdoptedNewSession;
}

}  // namespace telemanip::protocol
