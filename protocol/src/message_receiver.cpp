#include "telemanip/protocol/message_receiver.hpp"

namespace telemanip::protocol {

JsonObject rejected_by_reason_json(const ReceiveCounters& c) {
  JsonObject o;
  for (std::size_t i = 1; i < c.rejected.size(); ++i) o.add(to_string(static_cast<DecodeStatus>(i)), c.rejected[i]);
  return o;
}

}  // namespace telemanip::protocol
