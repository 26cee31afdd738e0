// libFuzzer target: arbitrary bytes into both receivers (keyed and insecure), the exact
// path a datagram from the network takes. Crashes, sanitizer reports and accepted messages
// with non-finite fields are findings.
#include <cmath>
#include <cstdint>
#include <cstdlib>

#include "telemanip/protocol/message_receiver.hpp"

using namespace telemanip::protocol;

namespace {
Key fuzz_key() {
  Key k{};
  for (std::size_t i = 0; i < k.size(); ++i) k[i] = static_cast<std::uint8_t>(i);
  return k;
}
const Authenticator keyed{fuzz_key()};
const Authenticator insecure{std::nullopt};
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::span<const std::uint8_t> d(data, size);
  std::int64_t now = 0;
  for (const Authenticator* a : {&keyed, &insecure}) {
    MessageReceiver<CommandMsg> commands(*a);
    MessageReceiver<FeedbackMsg> feedback(*a);
    if (commands.on_datagram(d, ++now) == DecodeStatus::kOk) {
      const auto& m = commands.newest();
      if (!std::isfinite(m.gamma_l_rad) || !std::isfinite(m.q_l_rad)) std::abort();
    }
    if (feedback.on_datagram(d, ++now) == DecodeStatus::kOk) {
      const auto& m = feedback.newest();
      if (!std::isfinite(m.gamma_r_rad) || !std::isfinite(m.f_k_n) || m.b > 1) std::abort();
    }
    // A second identical datagram must be rejected as a replay, never accepted twice.
    if (commands.counters().accepted == 1 && commands.on_datagram(d, ++now) == DecodeStatus::kOk) std::abort();
  }
  return 0;
}
