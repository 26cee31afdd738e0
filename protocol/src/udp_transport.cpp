#include "telemanip/protocol/udp_transport.hpp"

#include <sched.h>

#include <algorithm>
#include <cstring>

#include <boost/asio/io_context.hpp>
#include <boost/asio/ip/udp.hpp>

#include "telemanip/common/config_error.hpp"

namespace telemanip::protocol {

namespace asio = boost::asio;
using asio::ip::udp;

struct UdpTransport::Impl {
  asio::io_context io;
  udp::socket socket{io};
  std::optional<udp::endpoint> peer;
  udp::endpoint last_sender;
};

namespace {
udp::endpoint resolve(const Endpoint& e) {
  boost::system::error_code ec;
  const auto addr = asio::ip::make_address(e.address == "localhost" ? "127.0.0.1" : e.address, ec);
  if (ec) throw ConfigError("'" + e.address + "' is not an IP address");
  return udp::endpoint(addr, e.port);
}
bool send_datagram(udp::socket& socket, const udp::endpoint& to, std::span<const std::uint8_t> datagram,
                   UdpCounters& counters) {
  boost::system::error_code ec;
  socket.send_to(asio::buffer(datagram.data(), datagram.size()), to, 0, ec);
  if (ec) {
    ++counters.send_errors;  // e.g. ECONNREFUSED while the peer is down: keep going
    return false;
  }
  return true;
}
PeerAddress address_of(const udp::endpoint& ep) {
  PeerAddress a;
  const std::size_t n = std::min<std::size_t>(ep.size(), a.bytes.size());
  std::memcpy(a.bytes.data(), ep.data(), n);
  a.size = static_cast<std::uint8_t>(n);
  return a;
}
udp::endpoint endpoint_of(const PeerAddress& a) {
  udp::endpoint ep;
  std::memcpy(ep.data(), a.bytes.data(), a.size);
  ep.resize(a.size);
  return ep;
}
}  // namespace

UdpTransport::UdpTransport(const Endpoint& bind, const std::optional<Endpoint>& peer)
    : impl_(std::make_unique<Impl>()) {
  const udp::endpoint local = resolve(bind);
  boost::system::error_code ec;
  impl_->socket.open(local.protocol(), ec);
  if (ec) throw ConfigError("cannot open UDP socket: " + ec.message());
  impl_->socket.bind(local, ec);
  if (ec) throw ConfigError("cannot bind UDP " + bind.to_string() + ": " + ec.message());
  impl_->socket.non_blocking(true);
  // Room for bursts (a flood must not starve the loop of the real peer's datagrams).
  impl_->socket.set_option(asio::socket_base::receive_buffer_size(1 << 21), ec);
  if (peer) impl_->peer = resolve(*peer);
}

UdpTransport::~UdpTransport() = default;

bool UdpTransport::send(std::span<const std::uint8_t> datagram) {
  if (!impl_->peer) return false;
  return sent(send_datagram(impl_->socket, *impl_->peer, datagram, counters_));
}

PeerAddress UdpTransport::last_sender() const {
  return address_of(impl_->last_sender);
}

bool UdpTransport::send_to(const PeerAddress& to, std::span<const std::uint8_t> datagram) {
  if (to.size == 0) return false;
  return sent(send_datagram(impl_->socket, endpoint_of(to), datagram, counters_));
}

bool UdpTransport::sent(bool ok) {
  if (ok && yield_after_send_) ::sched_yield();
  return ok;
}

int UdpTransport::native_fd() {
  return impl_->socket.native_handle();
}

std::size_t UdpTransport::receive(std::span<std::uint8_t> buf) {
  // Errors queued on the socket (e.g. ICMP port unreachable after a send while the peer is
  // down) are consumed one per call to receive_from; a bounded number per call keeps a storm
  // of them from holding the loop.
  for (int attempt = 0; attempt < 64; ++attempt) {
    boost::system::error_code ec;
    const std::size_t n = impl_->socket.receive_from(asio::buffer(buf.data(), buf.size()), impl_->last_sender, 0, ec);
    if (!ec) return n == 0 ? 1 : n;  // an empty datagram comes back as a 1-byte, truncated one
    if (ec == asio::error::would_block || ec == asio::error::try_again) return 0;
    if (ec == asio::error::message_size) return buf.size();  // longer than buf: oversized
    ++counters_.receive_errors;
  }
  return 0;
}

void UdpTransport::reply_to_last_sender() {
  impl_->peer = impl_->last_sender;
}
bool UdpTransport::has_peer() const {
  return impl_->peer.has_value();
}

PeerAddress UdpTransport::peer_address() const {
  return impl_->peer ? address_of(*impl_->peer) : PeerAddress{};
}

std::string UdpTransport::to_string(const PeerAddress& a) {
  if (a.size == 0) return "(none yet)";
  const udp::endpoint ep = endpoint_of(a);
  return ep.address().to_string() + ":" + std::to_string(ep.port());
}

std::string UdpTransport::peer_string() const {
  if (!impl_->peer) return "(none yet)";
  return impl_->peer->address().to_string() + ":" + std::to_string(impl_->peer->port());
}

std::uint16_t UdpTransport::local_port() const {
  return impl_->socket.local_endpoint().port();
}

}  // namespace telemanip::protocol
