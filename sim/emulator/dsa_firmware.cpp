#include "dsa_firmware.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>

#include "telemanip/devices/dsa/pad_layout.hpp"

namespace telemanip::emulator {

using namespace devices::dsa;

namespace {
constexpr std::uint8_t kTerminalQuery[4] = {0x1B, 0x5B, 0x35, 0x6E};  // ESC [ 5 n
constexpr std::int64_t kBootCodeSpacingNs = 400'000'000;              // 3 codes within 0.82 s
}  // namespace

DsaFirmware::DsaFirmware(const DsaFirmwareParams& p, std::int64_t power_up_ns)
    : p_(p), power_up_ns_(power_up_ns), rng_(p.seed) {
  left_idx_ = distal_pad_indices(1, false);
  right_idx_ = distal_pad_indices(5, false);
  // A few texels of each distal pad read a standing offset (the sensor's own bias).
  for (const auto* idx : {&left_idx_, &right_idx_}) {
    for (int k = 0; k < p.biased_texels; ++k) {
      const int t = (*idx)[rng_() % devices::kTexels];
      bias_[t] = static_cast<std::uint16_t>(p.bias_counts / 2 + rng_() % (p.bias_counts / 2 + 1));
    }
  }
}

void DsaFirmware::receive(std::span<const std::uint8_t> bytes, std::int64_t now_ns) {
  const bool booted = now_ns - power_up_ns_ >= static_cast<std::int64_t>(p_.boot_s * 1e9);
  if (!booted) {
    counters_.dropped_commands += bytes.empty() ? 0 : 1;
    return;  // the controller is not listening yet
  }
  parser_.feed(bytes, [this](const Packet& pk) { handle(pk.id, pk.payload); });
}

void DsaFirmware::reply(std::uint8_t id, std::span<const std::uint8_t> payload) {
  std::array<std::uint8_t, kMaxPacketBytes> buf{};
  const std::size_t n = encode_packet(id, payload, buf);
  replies_.insert(replies_.end(), buf.begin(), buf.begin() + n);
}

void DsaFirmware::reply_error(std::uint8_t id, std::uint16_t code) {
  std::uint8_t e[2];
  put_u16(e, code);
  reply(id, e);
}

void DsaFirmware::handle(std::uint8_t id, std::span<const std::uint8_t> payload) {
  ++counters_.commands;
  switch (id) {
    case kControllerInfo: {
      std::uint8_t r[18] = {};
      put_u32(r + 2, 0x00C0FFEE);  // serial
      r[6] = 3;                    // hw
      put_u16(r + 7, 293);         // sw R293: one frame when asked for one
      r[9] = static_cast<std::uint8_t>(0x80 | (pushing_ ? 0x40 : 0));
      reply(id, r);
      return;
    }
    case kSensorInfo: {
      std::uint8_t r[12] = {};
      put_u16(r + 2, kMatrices);
      reply(id, r);
      return;
    }
    case kMatrixInfo: {
      if (payload.size() != 1 || payload[0] >= kMatrices) return reply_error(id, kRangeError);
      MatrixInfo mi;
      mi.texel_width_mm = mi.texel_height_mm = 3.4f;
      const bool distal = payload[0] % 2 == 1;
      mi.cells_x = static_cast<std::uint16_t>(distal ? kDistalCellsX : kProximalCellsX);
      mi.cells_y = static_cast<std::uint16_t>(distal ? kDistalCellsY : kProximalCellsY);
      std::uint8_t r[kMatrixInfoBytes];
      encode_matrix_info(mi, r);
      reply(id, r);
      return;
    }
    case kAcquisition: {
      if (payload.size() != 3) return reply_error(id, kNotEnoughParams);
      const bool acquire = payload[0] & kAcquireFlag;
      const std::uint16_t rate = get_u16(payload.data() + 1);
      rle_ = payload[0] & kRleFlag;
      pushing_ = acquire && rate > 0;
      single_frame_ = acquire && rate == 0;
      reply_error(id, kSuccess);
      return;
    }
    case kSetSensitivity:
      if (payload.size() != 6) return reply_error(id, kNotEnoughParams);
      if (!(payload[0] & 0x80)) reply_error(id, kSuccess);  // persistent writes get no reply
      return;
    case kSetThreshold:
      if (payload.size() != 2) return reply_error(id, kNotEnoughParams);
      threshold_ = std::min<std::uint16_t>(get_u16(payload.data()), 4095);
      reply_error(id, kSuccess);
      return;
    case kGetThreshold: {
      std::uint8_t r[4];
      put_u16(r, kSuccess);
      put_u16(r + 2, threshold_);
      reply(id, r);
      return;
    }
    default:
      reply_error(id, kCommandUnknown);
  }
}

void DsaFirmware::emit_frame(std::int64_t now_ns, const std::array<devices::TactileFrame, 2>& pads,
                             std::vector<std::uint8_t>& out) {
  texels_ = bias_;
  const std::array<int, devices::kTexels>* idx[2] = {&left_idx_, &right_idx_};
  for (int pad = 0; pad < 2; ++pad) {
    for (int i = 0; i < devices::kTexels; ++i) {
      const double counts = pads[pad].raw[i] * p_.counts_per_raw + texels_[(*idx[pad])[i]];
      texels_[(*idx[pad])[i]] = static_cast<std::uint16_t>(std::clamp(std::lround(counts), 0L, 4095L));
    }
  }
  for (auto& t : texels_) {
    if (t < threshold_) t = 0;  // the firmware's threshold rejects the noise floor
  }
  const auto ms =
      static_cast<std::uint32_t>(p_.clock_start_ms + static_cast<std::uint64_t>((now_ns - power_up_ns_) / 1'000'000));
  std::array<std::uint8_t, 5 + 2 * kFrameTexels> payload{};
  std::size_t n = encode_frame(ms, texels_, rle_, payload);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  if (rle_ && faults.rle_error_probability > 0.0 && u(rng_) < faults.rle_error_probability && n > 7) n -= 2;
  std::array<std::uint8_t, kMaxPacketBytes> pkt{};
  const std::size_t len = encode_packet(kFrame, std::span<const std::uint8_t>(payload.data(), n), pkt);
  if (faults.crc_error_probability > 0.0 && u(rng_) < faults.crc_error_probability) {
    pkt[kHeaderBytes + rng_() % n] ^= 0x10;
    ++counters_.corrupted_frames;
  }
  out.insert(out.end(), pkt.begin(), pkt.begin() + len);
  ++counters_.frames;
}

void DsaFirmware::tick(std::int64_t now_ns, bool line_idle, const std::array<devices::TactileFrame, 2>& pads,
                       std::vector<std::uint8_t>& out) {
  const std::int64_t since_ns = now_ns - power_up_ns_;
  const std::int64_t boot_ns = static_cast<std::int64_t>(p_.boot_s * 1e9);
  // About 1 s before it listens, the controller probes for a terminal three times.
  while (boot_codes_sent_ < 3 && since_ns >= boot_ns - 1'000'000'000 + boot_codes_sent_ * kBootCodeSpacingNs) {
    out.insert(out.end(), std::begin(kTerminalQuery), std::end(kTerminalQuery));
    ++boot_codes_sent_;
  }
  if (!replies_.empty()) {
    out.insert(out.end(), replies_.begin(), replies_.end());
    replies_.clear();
    return;
  }
  if (!(pushing_ || single_frame_) || !line_idle || now_ns < next_frame_ns_) return;
  emit_frame(now_ns, pads, out);
  single_frame_ = false;
  next_frame_ns_ = now_ns + static_cast<std::int64_t>(p_.frame_period_s * 1e9);
}

}  // namespace telemanip::emulator
