// delay_relay: a bidirectional UDP forwarder that delays, drops and duplicates datagrams with
// the same channel models (and spec strings) as the stations' shim. Needs no root and no netem.
//
//   local_station --remote RELAY_LISTEN  ->  relay --listen ADDR:PORT --forward REMOTE_ADDR:PORT
//
// Datagrams from the client on --listen go to --forward after --delay-fwd; replies that come
// back to the relay's forwarding socket go to the client after --delay-back. The client is
// --client ADDR:PORT, or else the first sender, kept for the relay's life: a datagram from
// anyone else is dropped and counted, so no other sender can take the return path. Datagrams
// longer than the stations' largest (kMaxDatagramSize) are dropped and counted, never
// truncated. One thread, one io_context: asynchronous receives and one steady_timer for the
// earliest due datagram.
#include <spdlog/spdlog.h>

#include <boost/asio.hpp>
#include <chrono>
#include <csignal>
#include <optional>

#include "telemanip/common/clock.hpp"
#include "telemanip/common/command_line.hpp"
#include "telemanip/common/config_error.hpp"
#include "telemanip/common/endpoint.hpp"
#include "telemanip/common/latency_histogram.hpp"
#include "telemanip/protocol/delay_shim.hpp"

using namespace telemanip;
namespace asio = boost::asio;
using asio::ip::udp;

namespace {

udp::endpoint to_asio(const Endpoint& e) {
  boost::system::error_code ec;
  const auto a = asio::ip::make_address(e.address == "localhost" ? "127.0.0.1" : e.address, ec);
  if (ec) throw ConfigError("'" + e.address + "' is not an IP address");
  return {a, e.port};
}

struct Direction {
  const char* name;
  protocol::DelayShim shim;
  std::uint64_t received = 0, sent = 0, send_errors = 0;
  std::uint64_t oversized = 0;      // longer than kMaxDatagramSize: dropped, not truncated
  std::uint64_t foreign = 0;        // from a sender other than the client (listen side) or the target
  LatencyHistogram added{250'000};  // actual hold time [ns], 0.25 ms bins
  LatencyHistogram error{10'000};   // actual minus intended [ns], 10 us bins
};

// The largest UDP payload, so that a long datagram is seen whole and counted, not cut.
using RxBuffer = std::array<std::uint8_t, 65536>;

class Relay {
 public:
  Relay(asio::io_context& io, const Endpoint& listen, const Endpoint& forward, protocol::ChannelModel fwd,
        protocol::ChannelModel back, std::optional<Endpoint> client)
      : front_(io),
        rear_(io),
        forward_(to_asio(forward)),
        timer_(io),
        dirs_{Direction{"fwd", protocol::DelayShim(std::move(fwd))},
              Direction{"back", protocol::DelayShim(std::move(back))}} {
    const auto l = to_asio(listen);
    boost::system::error_code ec;
    front_.open(l.protocol(), ec);
    if (!ec) front_.bind(l, ec);
    if (ec) throw ConfigError("cannot bind " + listen.to_string() + ": " + ec.message());
    rear_.open(forward_.protocol(), ec);
    if (!ec) rear_.bind(udp::endpoint(forward_.protocol(), 0), ec);
    if (ec) throw ConfigError("cannot open the forwarding socket: " + ec.message());
    if (client) client_ = to_asio(*client);
    receive_front();
    receive_rear();
  }

  void report() const {
    for (const auto& d : dirs_) {
      const auto& c = d.shim.counters();
      spdlog::info(
          "delay_relay {}: received {} sent {} lost {} duplicated {} overflow {} send_errors {} oversized {} "
          "foreign {} in_flight {} | "
          "held p50 {:.2f} ms p99 {:.2f} ms max {:.2f} ms | actual-intended p50 {:.3f} ms p99 {:.3f} ms max {:.3f} ms",
          d.name, d.received, d.sent, c.lost, c.duplicated, c.overflow, d.send_errors, d.oversized, d.foreign,
          d.shim.in_flight(), d.added.percentile_s(0.5) * 1e3, d.added.percentile_s(0.99) * 1e3, d.added.max_s() * 1e3,
          d.error.percentile_s(0.5) * 1e3, d.error.percentile_s(0.99) * 1e3, d.error.max_s() * 1e3);
    }
  }

 private:
  void receive_front() {
    front_.async_receive_from(asio::buffer(rx_front_), front_sender_, [this](auto ec, std::size_t n) {
      if (!ec) {
        if (!client_) client_ = front_sender_;  // the first sender is the client from now on
        if (front_sender_ == *client_) {
          accept(dirs_[0], n, rx_front_);
        } else {
          ++dirs_[0].foreign;
        }
      }
      if (ec != asio::error::operation_aborted) receive_front();
    });
  }
  void receive_rear() {
    rear_.async_receive_from(asio::buffer(rx_rear_), rear_sender_, [this](auto ec, std::size_t n) {
      if (!ec) {
        if (rear_sender_ == forward_) {
          accept(dirs_[1], n, rx_rear_);
        } else {
          ++dirs_[1].foreign;  // only the target's replies take the way back
        }
      }
      if (ec != asio::error::operation_aborted) receive_rear();
    });
  }
  void accept(Direction& d, std::size_t n, const RxBuffer& buf) {
    ++d.received;
    if (n > protocol::kMaxDatagramSize) {
      ++d.oversized;
      return;
    }
    d.shim.enqueue(std::span<const std::uint8_t>(buf.data(), n), clock_.now_ns());
    release_and_arm();
  }
  void release_and_arm() {
    const std::int64_t now = clock_.now_ns();
    for (int i = 0; i < 2; ++i) {
      auto& d = dirs_[i];
      d.shim.release_due(now, [&](std::span<const std::uint8_t> bytes, std::int64_t sent_ns, std::int64_t due_ns) {
        boost::system::error_code ec;
        if (i == 0) {
          rear_.send_to(asio::buffer(bytes.data(), bytes.size()), forward_, 0, ec);
        } else if (client_) {
          front_.send_to(asio::buffer(bytes.data(), bytes.size()), *client_, 0, ec);
        } else {
          ec = asio::error::not_connected;  // a reply before any sender on the listening side
        }
        if (ec) {
          ++d.send_errors;
          return;
        }
        ++d.sent;
        const std::int64_t left_ns = clock_.now_ns();
        d.added.record(left_ns - sent_ns);
        d.error.record(left_ns - due_ns);
      });
    }
    arm();
  }
  void arm() {
    const std::int64_t due = std::min(dirs_[0].shim.next_due_ns(), dirs_[1].shim.next_due_ns());
    if (due == INT64_MAX) return;
    timer_.expires_after(std::chrono::nanoseconds(std::max<std::int64_t>(0, due - clock_.now_ns())));
    timer_.async_wait([this](auto ec) {
      if (!ec) release_and_arm();
    });
  }

  udp::socket front_, rear_;
  udp::endpoint forward_, front_sender_, rear_sender_;
  std::optional<udp::endpoint> client_;
  asio::steady_timer timer_;
  MonotonicClock clock_;
  Direction dirs_[2];
  RxBuffer rx_front_{}, rx_rear_{};
};

}  // namespace

int run(int argc, char** argv) {
  CommandLine cli{"delay_relay: UDP forwarder with the shim's delay/loss models (no root, no netem)", "delay_relay"};
  std::string listen, forward, delay_fwd = "none", delay_back = "none", schedule, client;
  double duration_s = 0.0, step_s = 0.1;
  cli.text("--listen", listen, "ADDR:PORT the local station sends to")
      .text("--forward", forward, "ADDR:PORT of the remote station")
      .text("--client", client, "ADDR:PORT of the local station (default: the first sender, kept)")
      .text("--delay-fwd", delay_fwd, "channel listen -> forward: SPEC (as the stations' --delay)", true)
      .text("--delay-back", delay_back, "channel forward -> listen: SPEC", true)
      .number("--duration", duration_s, "stop after this long [s]; 0 = until SIGINT/SIGTERM")
      .text("--print-schedule", schedule,
            "print 't_s delay_ms' of SPEC every --step s for --duration s and exit (used by netem_scripts/vary)")
      .number("--step", step_s, "step of --print-schedule [s]");
  if (int rc = cli.parse(argc, argv); rc >= 0) return rc;

  if (!schedule.empty()) {
    protocol::ChannelModel m(protocol::parse_channel_spec(schedule));
    if (!(step_s > 0.0) || !(duration_s > 0.0))
      throw ConfigError("--print-schedule needs --step > 0 and --duration > 0");
    for (double t = 0.0; t <= duration_s + 1e-9; t += step_s) std::printf("%.3f %.3f\n", t, m.delay_at(t) * 1e3);
    return 0;
  }
  if (listen.empty() || forward.empty()) throw ConfigError("--listen ADDR:PORT and --forward ADDR:PORT are required");
  const auto l = parse_endpoint(listen), f = parse_endpoint(forward);
  std::optional<Endpoint> c;
  if (!client.empty()) c = parse_endpoint(client);
  protocol::ChannelModel fwd(protocol::parse_channel_spec(delay_fwd), 11),
      back(protocol::parse_channel_spec(delay_back), 12);
  asio::io_context io;
  Relay relay(io, l, f, std::move(fwd), std::move(back), c);
  asio::signal_set signals(io, SIGINT, SIGTERM);
  signals.async_wait([&](auto, int) { io.stop(); });
  asio::steady_timer stop_timer(io);
  if (duration_s > 0) {
    stop_timer.expires_after(std::chrono::nanoseconds(s_to_ns(duration_s)));
    stop_timer.async_wait([&](auto ec) {
      if (!ec) io.stop();
    });
  }
  spdlog::info("delay_relay: {} -> {} with '{}', back with '{}'", l.to_string(), f.to_string(), delay_fwd, delay_back);
  io.run();
  relay.report();
  return 0;
}

int main(int argc, char** argv) {
  return run_guarded("delay_relay", [&] { return run(argc, argv); });
}
