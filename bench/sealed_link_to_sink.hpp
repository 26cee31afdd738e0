#pragma once
// The local station's link for the loop benchmarks: a sealed session over UDP to a receiver
// socket in this process that stands in for the remote. It is never read: the kernel drops
// what overflows, which costs the sender nothing extra. Every command is sealed, as in a
// session (the handshake done in process).
#include "telemanip/common/clock.hpp"
#include "telemanip/common/endpoint.hpp"
#include "telemanip/protocol/link.hpp"
#include "telemanip/protocol/udp_transport.hpp"

namespace telemanip::bench {

inline protocol::Key bench_key() {
  protocol::Key key{};
  key.fill(1);
  return key;
}

struct SealedLinkToSink {
  // The session starts now on the loops' clock: one started at 0 would be past its lifetime
  // (1.5 x --rekey-after) on CLOCK_MONOTONIC, and nothing would be sealed at all.
  SealedLinkToSink() { protocol::establish_in_process(link.channel(), absent_remote, MonotonicClock().now_ns()); }

  protocol::UdpTransport sink{parse_endpoint("127.0.0.1:0", true), std::nullopt};
  protocol::UdpTransport transport{parse_endpoint("127.0.0.1:0", true), Endpoint{"127.0.0.1", sink.local_port()}};
  protocol::Authenticator auth{bench_key()};
  protocol::LocalLink link{auth, 1, protocol::ChannelModel(protocol::parse_channel_spec("none")), transport, false};
  protocol::SecureChannel absent_remote{auth, protocol::Role::kResponder};
};

}  // namespace telemanip::bench
