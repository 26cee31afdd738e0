#pragma once
// The DSACON32m driver: its own thread opens the line, waits out the controller's boot, checks
// the two distal matrices' geometry, sets threshold and sensitivity, starts push mode with RLE,
// tares each texel on the first frames, and then turns every good frame into the two 68-texel
// pads in newtons-calibrated units, stamped on the host clock. The control side takes the
// newest pair, lock-free. A bad packet or frame is counted and dropped; repeated errors,
// silence or a closed line latch a fault and the line is reopened; nothing leaves the thread
// as an exception (the ROS driver died of one, issue #201).
#include <array>
#include <atomic>
#include <cstdint>
#include <memory>
#include <string>
#include <thread>

#include "telemanip/common/clock.hpp"
#include "telemanip/common/snapshot.hpp"
#include "telemanip/devices/device_health.hpp"
#include "telemanip/devices/dsa/device_clock.hpp"
#include "telemanip/devices/dsa/dsa_protocol.hpp"
#include "telemanip/devices/hand.hpp"
#include "telemanip/devices/io/byte_stream.hpp"
#include "telemanip/devices/sdh2/sdh2_hand_config.hpp"

namespace telemanip::devices {

struct TactilePair {
  std::array<TactileFrame, 2> pad{};  // [left, right]; sequence 0 = none yet
  std::int64_t arrival_ns = 0;        // when the frame's last byte was read [host ns]
};

struct DsaCounters {
  std::atomic<std::uint64_t> frames{0}, crc_errors{0}, frame_errors{0}, oversize{0}, skipped_bytes{0};
  std::atomic<std::uint64_t> reopens{0}, faults{0}, clock_restarts{0};
};

// Counts to calibrated texel units: offset removed, newtons per count, 4095 = 3 N.
std::uint16_t calibrate_texel(std::uint16_t counts, double offset_counts, double newton_per_count);

class DsaReader {
 public:
  DsaReader(const Sdh2HandConfig& cfg, Clock& clock);
  ~DsaReader();
  DsaReader(const DsaReader&) = delete;
  DsaReader& operator=(const DsaReader&) = delete;

  void start();
  void stop();
  // Blocks (at start only) until the tare is done and frames flow, or timeout; why says what
  // failed last.
  bool wait_ready(double timeout_s, std::string& why) const;
  TactilePair newest() const { return newest_.read(); }
  // The last start-up failure, one line (static storage).
  const char* start_error() const { return last_error_.load(); }
  const LineHealth& health() const { return health_; }
  const DsaCounters& counters() const { return counters_; }

 private:
  void run();
  bool open_and_configure();
  bool command(std::uint8_t id, std::span<const std::uint8_t> payload, std::span<std::uint8_t> reply,
               std::size_t& reply_len, double timeout_s);
  void pump(int timeout_ms);  // reads what is there and handles every packet
  void on_packet(const dsa::Packet& p, std::int64_t arrival_ns);
  void on_frame(std::span<const std::uint8_t> payload, std::int64_t arrival_ns);
  void fault(const char* reason);

  Sdh2HandConfig cfg_;
  Clock& clock_;
  std::unique_ptr<ByteStream> line_;
  dsa::PacketParser parser_;
  dsa::DeviceClock device_clock_;
  std::array<int, kTexels> idx_[2];
  std::array<std::uint16_t, dsa::kFrameTexels> texels_{};
  std::array<double, dsa::kFrameTexels> tare_sum_{}, tare_{};
  int tare_count_ = 0;
  bool tared_ = false;
  int error_score_ = 0;
  bool streaming_ = false;  // configured and pushing: only then are frames published
  std::int64_t last_good_frame_ns_ = 0;
  std::uint64_t sequence_ = 0;
  // A command's reply, caught by on_packet while command() waits.
  std::uint8_t awaited_id_ = 0xFF;
  bool reply_seen_ = false;
  std::array<std::uint8_t, dsa::kMaxPayload> reply_{};
  std::size_t reply_len_ = 0;

  Snapshot<TactilePair> newest_;
  LineHealth health_;
  DsaCounters counters_;
  std::atomic<bool> ready_{false};
  std::atomic<bool> stop_{false};
  std::atomic<const char*> last_error_{"not started"};
  std::thread thread_;
};

}  // namespace telemanip::devices
