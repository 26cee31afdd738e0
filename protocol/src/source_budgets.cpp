#include "telemanip/protocol/source_budgets.hpp"

#include <algorithm>
#include <cstring>

namespace telemanip::protocol {

bool gcra_allows(std::int64_t& tat_ns, std::int64_t now_ns, std::int64_t interval_ns, int burst) {
  const std::int64_t tat = std::max(tat_ns, now_ns);
  if (tat - now_ns > (burst - 1) * interval_ns) return false;
  tat_ns = tat + interval_ns;
  return true;
}

SourceBudgets::Entry& SourceBudgets::entry_for(const PeerAddress& from, std::int64_t now_ns) {
  Entry* oldest = &entries_[0];
  for (auto& e : entries_) {
    if (e.used && e.address.size == from.size &&
        std::memcmp(e.address.bytes.data(), from.bytes.data(), from.size) == 0) {
      e.last_seen_ns = now_ns;
      return e;
    }
    if (!e.used || (oldest->used && e.last_seen_ns < oldest->last_seen_ns)) oldest = &e;
  }
  *oldest = Entry{};
  oldest->address = from;
  oldest->used = true;
  oldest->last_seen_ns = now_ns;
  return *oldest;
}

bool SourceBudgets::allow_hello(const PeerAddress& from, std::int64_t now_ns) {
  return gcra_allows(entry_for(from, now_ns).hello_tat_ns, now_ns, cfg_.hello_interval_ns, cfg_.hello_burst);
}

bool SourceBudgets::allow_retry(const PeerAddress& from, std::int64_t now_ns) {
  Entry& e = entry_for(from, now_ns);
  if (e.retried && now_ns - e.last_retry_ns < cfg_.retry_interval_ns) return false;
  e.retried = true;
  e.last_retry_ns = now_ns;
  return true;
}

}  // namespace telemanip::protocol
