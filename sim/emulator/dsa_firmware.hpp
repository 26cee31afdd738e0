#pragma once
// The DSACON32m tactile controller as its binary protocol shows it: silent while it boots,
// then "ESC [ 5 n" three times, then commands answered (controller, sensor and matrix info,
// acquisition, sensitivity, threshold) and frames pushed at up to 30 fps, never faster than
// the line carries them. Pure: the emulator feeds it bytes, time and the pads' images.
#include <array>
#include <cstdint>
#include <random>
#include <span>
#include <vector>

#include "telemanip/devices/dsa/dsa_protocol.hpp"
#include "telemanip/devices/hand.hpp"

namespace telemanip::emulator {

struct DsaFirmwareParams {
  double boot_s = 8.0;                 // silent after power-up; commands are lost
  double frame_period_s = 1.0 / 30.0;  // "for now: 30 FPS"
  std::uint32_t clock_start_ms = 0;    // the controller's ms clock at power-up (wraps at 2^32)
  double counts_per_raw = 1.0;         // the sensor's gain against the synthesiser's units
  int biased_texels = 6;               // per distal pad, a standing offset the tare removes
  std::uint16_t bias_counts = 40;      // at most this much
  std::uint64_t seed = 1;
};

struct DsaFirmwareFaults {
  double crc_error_probability = 0.0;  // a frame goes out with one byte flipped
  double rle_error_probability = 0.0;  // a frame goes out one RLE unit short (CRC valid)
};

struct DsaFirmwareCounters {
  std::uint64_t frames = 0, commands = 0, dropped_commands = 0, corrupted_frames = 0;
};

class DsaFirmware {
 public:
  DsaFirmware(const DsaFirmwareParams& p, std::int64_t power_up_ns);
  // Bytes from the driver.
  void receive(std::span<const std::uint8_t> bytes, std::int64_t now_ns);
  // Bytes due now (boot codes, replies, a frame when one is due and the line is idle) are
  // appended to out; pads are the two distal images [left = matrix 1, right = matrix 5].
  void tick(std::int64_t now_ns, bool line_idle, const std::array<devices::TactileFrame, 2>& pads,
            std::vector<std::uint8_t>& out);
  // The driver re-opened the line: pending replies are lost, pushing goes on.
  void line_reset() { replies_.clear(); }
  DsaFirmwareFaults faults;
  const DsaFirmwareCounters& counters() const { return counters_; }
  bool pushing() const { return pushing_; }

 private:
  void handle(std::uint8_t id, std::span<const std::uint8_t> payload);
  void reply(std::uint8_t id, std::span<const std::uint8_t> payload);
  void reply_error(std::uint8_t id, std::uint16_t code);
  void emit_frame(std::int64_t now_ns, const std::array<devices::TactileFrame, 2>& pads,
                  std::vector<std::uint8_t>& out);

  DsaFirmwareParams p_;
  std::int64_t power_up_ns_;
  int boot_codes_sent_ = 0;
  devices::dsa::PacketParser parser_;
  std::vector<std::uint8_t> replies_;
  bool pushing_ = false, rle_ = true, single_frame_ = false;
  std::uint16_t threshold_ = 0;
  std::int64_t next_frame_ns_ = 0;
  std::array<std::uint16_t, devices::dsa::kFrameTexels> bias_{};
  std::array<std::uint16_t, devices::dsa::kFrameTexels> texels_{};
  std::array<int, devices::kTexels> left_idx_{}, right_idx_{};
  std::mt19937_64 rng_;
  DsaFirmwareCounters counters_;
};

}  // namespace telemanip::emulator
