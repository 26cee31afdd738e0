// The physical floor for the stations' software latency: a bare blocking UDP ping-pong on
// loopback with the stations' datagram sizes (70 bytes out, 128 back: wire v4); one-way = RTT / 2.
// Usage: bench_udp_pingpong [--count 20000]
#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cstdio>
#include <cstring>
#include <thread>

#include "telemanip/common/clock.hpp"
#include "telemanip/common/latency_histogram.hpp"

using namespace telemanip;

int main(int argc, char** argv) {
  int count = 20000;
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--count") && i + 1 < argc) count = std::atoi(argv[++i]);
  }
  auto make = [] {
    const int fd = socket(AF_INET, SOCK_DGRAM, 0);
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof a);
    socklen_t len = sizeof a;
    getsockname(fd, reinterpret_cast<sockaddr*>(&a), &len);
    return std::make_pair(fd, a);
  };
  auto [ping, ping_addr] = make();
  auto [pong, pong_addr] = make();
  std::thread echo([&, pong = pong, ping_addr = ping_addr] {
    unsigned char buf[256];
    unsigned char reply[128] = {};
    for (int i = 0; i < count; ++i) {
      if (recv(pong, buf, sizeof buf, 0) <= 0) break;
      sendto(pong, reply, sizeof reply, 0, reinterpret_cast<const sockaddr*>(&ping_addr), sizeof ping_addr);
    }
  });
  unsigned char out[70] = {}, in[256];
  LatencyHistogram one_way(100);  // 0.1 us bins
  for (int i = 0; i < count; ++i) {
    const std::int64_t t0 = monotonic_now_ns();
    sendto(ping, out, sizeof out, 0, reinterpret_cast<const sockaddr*>(&pong_addr), sizeof pong_addr);
    recv(ping, in, sizeof in, 0);
    one_way.record((monotonic_now_ns() - t0) / 2);
  }
  echo.join();
  std::printf(
      "bare UDP ping-pong on loopback (70 B / 128 B), one-way = RTT/2 over %d: p50 %.1f us, p99 %.1f us, max %.1f us\n",
      count, one_way.percentile_us(0.5), one_way.percentile_us(0.99), one_way.max_us());
  close(ping);
  close(pong);
  return 0;
}
