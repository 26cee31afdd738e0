#pragma once
// The responder's handshake budgets, kept per source address in a small fixed table, so that
// one address cannot spend another's: a stranger who floods HELLOs or command-shaped frames
// spends only its own address's HELLO rate and RETRY interval, and the genuine initiator's
// first RETRY after a restart goes out at once. When the table is full the entry seen least
// recently is replaced; a replaced entry comes back with a full budget, so churning the table
// (spoofed addresses) can only give a victim more budget, never less. Every reply these
// budgets allow is no larger than the datagram that asked for it (no amplification). No
// allocation; a linear scan of kEntries entries.
#include <array>
#include <cstdint>

#include "telemanip/protocol/datagram_transport.hpp"

namespace telemanip::protocol {

struct SourceBudgetConfig {
  std::int64_t hello_interval_ns = 100'000'000;  // per source: sustained HELLO rate 1 per this ...
  int hello_burst = 4;                           // ... with bursts of this many
  std::int64_t retry_interval_ns = 250'000'000;  // per source: at most one RETRY per this
};

class SourceBudgets {
 public:
  static constexpr std::size_t kEntries = 64;

  explicit SourceBudgets(SourceBudgetConfig cfg = {}) : cfg_(cfg) {}

  // Whether an authentic HELLO from `from` may be processed now (and spends it).
  bool allow_hello(const PeerAddress& from, std::int64_t now_ns);
  // Whether a RETRY may go to `from` now (and spends it).
  bool allow_retry(const PeerAddress& from, std::int64_t now_ns);

 private:
  struct Entry {
    PeerAddress address{};
    bool used = false;
    std::int64_t last_seen_ns = 0;
    std::int64_t hello_tat_ns = INT64_MIN;  // GCRA theoretical arrival time
    bool retried = false;
    std::int64_t last_retry_ns = 0;
  };
  Entry& entry_for(const PeerAddress& from, std::int64_t now_ns);

  SourceBudgetConfig cfg_;
  std::array<Entry, kEntries> entries_{};
};

// GCRA (a leaky bucket as a single time): one event per interval_ns sustained, burst at once.
// tat_ns is the bucket's theoretical arrival time; true (and tat_ns moved on) when allowed.
bool gcra_allows(std::int64_t& tat_ns, std::int64_t now_ns, std::int64_t interval_ns, int burst);

}  // namespace telemanip::protocol
