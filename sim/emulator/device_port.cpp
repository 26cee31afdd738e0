#include "device_port.hpp"

#include <fcntl.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <filesystem>

#include "telemanip/common/config_error.hpp"
#include "telemanip/devices/io/byte_stream.hpp"

namespace telemanip::emulator {

DevicePort::DevicePort(const std::string& spec, std::int64_t byte_ns, std::uint64_t seed)
    : spec_(spec), byte_ns_(byte_ns), rng_(seed) {
  std::string why;
  if (spec.rfind("pty:", 0) == 0) {
    is_pty_ = true;
    link_path_ = spec.substr(4);
    if (link_path_.empty()) throw ConfigError("--" + spec + ": expected pty:LINK_PATH");
    address_ = link_path_;
    open_line();
    if (peer_fd_ < 0) throw ConfigError("cannot open a pty for " + link_path_);
  } else if (spec.rfind("tcp:", 0) == 0) {
    const std::string hp = spec.substr(4);
    const auto colon = hp.rfind(':');
    if (colon == std::string::npos) throw ConfigError(spec + ": expected tcp:HOST:PORT");
    int port = 0;
    listen_fd_ = devices::listen_tcp(hp.substr(0, colon), std::atoi(hp.substr(colon + 1).c_str()), port, why);
    if (listen_fd_ < 0) throw ConfigError(spec + ": " + why);
    ::fcntl(listen_fd_, F_SETFL, ::fcntl(listen_fd_, F_GETFL) | O_NONBLOCK);
    address_ = "tcp:" + hp.substr(0, colon) + ":" + std::to_string(port);
  } else {
    throw ConfigError(spec + ": expected pty:LINK_PATH or tcp:HOST:PORT");
  }
}

DevicePort::~DevicePort() {
  close_line();
  if (listen_fd_ >= 0) ::close(listen_fd_);
  if (is_pty_) {
    std::error_code ec;
    std::filesystem::remove(link_path_, ec);
  }
}

void DevicePort::open_line() {
  if (!is_pty_) return;
  std::string why;
  devices::PtyEnd end = devices::open_pty_master(why);
  if (end.master_fd < 0) return;
  peer_fd_ = end.master_fd;
  pty_path_ = end.slave_path;
  // Point the stable name at the new pty atomically (a USB serial adapter re-enumerating).
  const std::string tmp = link_path_ + ".new";
  std::error_code ec;
  std::filesystem::remove(tmp, ec);
  std::filesystem::create_symlink(pty_path_, tmp, ec);
  std::filesystem::rename(tmp, link_path_, ec);
  reconnected_ = true;
  ++connections_;
}

void DevicePort::close_line() {
  if (peer_fd_ >= 0) ::close(peer_fd_);
  peer_fd_ = -1;
  rx_.clear();
  tx_.clear();
  rx_ready_ = 0;
}

void DevicePort::disconnect(std::int64_t now_ns, double down_s) {
  close_line();
  if (is_pty_) {
    std::error_code ec;
    std::filesystem::remove(link_path_, ec);  // the device is gone from /dev
  }
  down_until_ns_ = now_ns + static_cast<std::int64_t>(down_s * 1e9);
}

bool DevicePort::take_reconnected() {
  const bool r = reconnected_;
  reconnected_ = false;
  return r;
}

void DevicePort::service(std::int64_t now_ns) {
  if (down_until_ns_ >= 0) {
    if (now_ns < down_until_ns_) {
      if (listen_fd_ >= 0) {  // refuse (accept and drop) while the cable is out
        const int fd = ::accept(listen_fd_, nullptr, nullptr);
        if (fd >= 0) ::close(fd);
      }
      return;
    }
    down_until_ns_ = -1;
    open_line();
  }
  if (listen_fd_ >= 0 && peer_fd_ < 0) {
    peer_fd_ = ::accept4(listen_fd_, nullptr, nullptr, SOCK_NONBLOCK | SOCK_CLOEXEC);
    if (peer_fd_ >= 0) {
      // A device answers at once: no Nagle delay on its replies (the driver sets the same).
      const int one = 1;
      ::setsockopt(peer_fd_, IPPROTO_TCP, TCP_NODELAY, &one, sizeof one);
      reconnected_ = true;
      ++connections_;
    }
  }
  if (peer_fd_ < 0) return;
  // Read everything the driver wrote; it "arrives" one byte time after the previous byte.
  now_ns_ = now_ns;
  std::uint8_t buf[4096];
  while (true) {
    const ssize_t n = ::read(peer_fd_, buf, sizeof buf);
    if (n > 0) {
      // An idle wire starts carrying the new bytes now; a busy one after those before them.
      if (rx_ready_ == rx_.size()) rx_clock_ns_ = std::max(rx_clock_ns_, now_ns);
      rx_.insert(rx_.end(), buf, buf + n);
      continue;
    }
    if (n == 0 && !is_pty_) {  // the TCP driver went away: wait for the next one
      close_line();
      return;
    }
    break;  // EAGAIN, or EIO on a pty nobody holds open
  }
  while (rx_ready_ < rx_.size() && rx_clock_ns_ + byte_ns_ <= now_ns) {
    rx_clock_ns_ += byte_ns_;
    ++rx_ready_;
  }
  // Write what the line can have carried by now.
  if (faults.stalled) return;
  std::size_t due = 0;
  while (due < tx_.size() && tx_clock_ns_ + byte_ns_ <= now_ns) {
    tx_clock_ns_ += byte_ns_;
    ++due;
  }
  if (due == 0) return;
  std::uint8_t out[4096];
  std::size_t k = 0;
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (std::size_t i = 0; i < due && k + 2 < sizeof out; ++i) {
    const std::uint8_t b = tx_.front();
    tx_.pop_front();
    if (faults.garbage_byte_probability > 0.0 && u(rng_) < faults.garbage_byte_probability) {
      out[k++] = static_cast<std::uint8_t>(rng_() & 0xFF);
    }
    if (faults.drop_byte_probability > 0.0 && u(rng_) < faults.drop_byte_probability) continue;
    out[k++] = b;
  }
  const ssize_t w = ::write(peer_fd_, out, k);
  if (w < 0 && errno != EAGAIN && !is_pty_) close_line();
}

std::size_t DevicePort::take_input(std::span<std::uint8_t> out) {
  std::size_t n = 0;
  while (n < out.size() && rx_ready_ > 0) {
    out[n++] = rx_.front();
    rx_.pop_front();
    --rx_ready_;
  }
  return n;
}

void DevicePort::send(std::span<const std::uint8_t> bytes) {
  if (peer_fd_ < 0) return;  // nobody on the line: the bytes are lost, as on a real wire
  if (tx_.empty()) tx_clock_ns_ = std::max(tx_clock_ns_, now_ns_);
  tx_.insert(tx_.end(), bytes.begin(), bytes.end());
}

void DevicePort::send(std::string_view text) {
  send(std::span<const std::uint8_t>(reinterpret_cast<const std::uint8_t*>(text.data()), text.size()));
}

}  // namespace telemanip::emulator
