#pragma once
// Where datagrams physically go: a UDP socket in the stations, an in-memory pipe in the
// virtual-time runner. The link logic above it (sender, shim, receiver) is the same in both.
#include <array>
#include <cstdint>
#include <span>
#include <string>

namespace telemanip::protocol {

// Where a datagram came from, kept opaque (a socket address) so that a reply can go back to
// it later - through the delay shim - without making it the peer.
struct PeerAddress {
  std::array<std::uint8_t, 28> bytes{};  // room for a sockaddr_in6
  std::uint8_t size = 0;                 // 0 = none
};

class DatagramTransport {
 public:
  virtual ~DatagramTransport() = default;
  // Sends one datagram to the current peer; false if it could not be sent (counted by caller).
  virtual bool send(std::span<const std::uint8_t> datagram) = 0;
  // Copies the next pending datagram into buf and returns its length (a datagram longer than
  // buf comes back as buf.size() + 1 bytes' worth: truncated, so the receiver rejects it as
  // oversized); returns 0 when nothing is pending. Never blocks.
  virtual std::size_t receive(std::span<std::uint8_t> buf) = 0;
  // The sender of the datagram last returned by receive(), and a send to such an address
  // (the handshake answers a HELLO there without changing the peer).
  virtual PeerAddress last_sender() const = 0;
  virtual bool send_to(const PeerAddress& to, std::span<const std::uint8_t> datagram) = 0;
  // Makes the sender of the datagram last returned by receive() the peer for send().
  virtual void reply_to_last_sender() = 0;
  virtual bool has_peer() const = 0;
  virtual std::string peer_string() const = 0;
};

}  // namespace telemanip::protocol
