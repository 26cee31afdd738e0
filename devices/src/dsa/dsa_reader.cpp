#include "telemanip/devices/dsa/dsa_reader.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>

#include "telemanip/devices/dsa/pad_layout.hpp"

namespace telemanip::devices {

using namespace dsa;

std::uint16_t calibrate_texel(std::uint16_t counts, double offset_counts, double newton_per_count) {
  const double n = std::max(0.0, counts - offset_counts) * newton_per_count;
  const double raw = n * (kTexelMaxRaw / kTexelFullScale_N);
  return static_cast<std::uint16_t>(std::min<long>(kTexelMaxRaw, std::lround(raw)));
}

DsaReader::DsaReader(const Sdh2HandConfig& cfg, Clock& clock) : cfg_(cfg), clock_(clock) {
  idx_[0] = distal_pad_indices(cfg.left_matrix, cfg.mirror_columns);
  idx_[1] = distal_pad_indices(cfg.right_matrix, cfg.mirror_columns);
  tared_ = cfg.tare_frames == 0;
  newest_.publish(TactilePair{});
}

DsaReader::~DsaReader() {
  stop();
}

void DsaReader::start() {
  stop_ = false;
  thread_ = std::thread([this] { run(); });
}

void DsaReader::stop() {
  stop_ = true;
  if (thread_.joinable()) thread_.join();
}

bool DsaReader::wait_ready(double timeout_s, std::string& why) const {
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  while (!ready_ && std::chrono::steady_clock::now() < end) std::this_thread::sleep_for(std::chrono::milliseconds(20));
  why = last_error_.load();
  return ready_;
}

void DsaReader::fault(const char* reason) {
  last_error_ = reason;
  if (health_.state() != LineState::kFault) ++counters_.faults;
  health_.set(LineState::kFault, reason);
  line_.reset();
  ++counters_.reopens;
}

void DsaReader::run() {
  while (!stop_) {
    try {
      if (!line_) {
        if (!open_and_configure()) {
          line_.reset();
          const auto until = clock_.now_ns() + s_to_ns(cfg_.reconnect_period_s);
          while (!stop_ && clock_.now_ns() < until) std::this_thread::sleep_for(std::chrono::milliseconds(10));
          continue;
        }
      }
      pump(20);
      if (!line_) continue;  // the line died inside pump
      if (clock_.now_ns() - last_good_frame_ns_ > s_to_ns(cfg_.frame_timeout_ms * 1e-3)) {
        fault("tactile: no frame within the frame timeout");
      } else if (error_score_ > cfg_.errors_to_reopen) {
        error_score_ = 0;
        fault("tactile: repeated frame errors");
      }
    } catch (...) {  // nothing may end this thread but stop()
      fault("tactile: internal error in the reader");
    }
  }
  if (line_) {  // leave the controller quiet for the next program
    std::uint8_t pkt[16];
    const std::uint8_t stop_payload[3] = {0, 0, 0};
    const std::size_t n = encode_packet(kAcquisition, stop_payload, pkt);
    line_->write_all(std::span<const std::uint8_t>(pkt, n), 100);
  }
}

void DsaReader::pump(int timeout_ms) {
  std::uint8_t buf[2048];
  const long n = line_->read_some(buf, timeout_ms);
  if (n < 0) {
    fault("tactile: the line closed");
    return;
  }
  if (n == 0) return;
  const std::int64_t arrival = clock_.now_ns();
  const auto before = parser_.counters();
  parser_.feed(std::span<const std::uint8_t>(buf, static_cast<std::size_t>(n)),
               [&](const Packet& p) { on_packet(p, arrival); });
  const auto& after = parser_.counters();
  const auto bad = (after.crc_errors - before.crc_errors) + (after.oversize - before.oversize);
  counters_.crc_errors += after.crc_errors - before.crc_errors;
  counters_.oversize += after.oversize - before.oversize;
  counters_.skipped_bytes += after.skipped_bytes - before.skipped_bytes;
  error_score_ += static_cast<int>(bad);
}

void DsaReader::on_packet(const Packet& p, std::int64_t arrival_ns) {
  if (p.id == kFrame) {
    on_frame(p.payload, arrival_ns);
    return;
  }
  if (p.id == awaited_id_ && !reply_seen_) {
    reply_len_ = std::min(p.payload.size(), reply_.size());
    std::memcpy(reply_.data(), p.payload.data(), reply_len_);
    reply_seen_ = true;
  }
}

void DsaReader::on_frame(std::span<const std::uint8_t> payload, std::int64_t arrival_ns) {
  FrameHeader h;
  const FrameError e = decode_frame(payload, h, texels_);
  if (e != FrameError::kNone) {
    ++counters_.frame_errors;
    ++error_score_;
    return;
  }
  error_score_ = std::max(0, error_score_ - 1);
  // A frame still pushed while the line is being configured (left from before a reconnect)
  // is no sign that the line works: only frames after push mode was granted count.
  if (!streaming_) return;
  last_good_frame_ns_ = arrival_ns;
  ++counters_.frames;
  const std::uint64_t restarts = device_clock_.restarts();
  const std::int64_t stamp = device_clock_.map(h.timestamp_ms, arrival_ns);
  if (device_clock_.restarts() != restarts) ++counters_.clock_restarts;
  if (!tared_) {
    // The tare: the fingers are open at start, so what a texel reads now is its offset.
    for (std::size_t i = 0; i < texels_.size(); ++i) tare_sum_[i] += texels_[i];
    if (++tare_count_ >= cfg_.tare_frames) {
      for (std::size_t i = 0; i < texels_.size(); ++i) tare_[i] = tare_sum_[i] / tare_count_;
      tared_ = true;
    }
    return;
  }
  TactilePair pair;
  pair.arrival_ns = arrival_ns;
  ++sequence_;
  for (int pad = 0; pad < 2; ++pad) {
    auto& f = pair.pad[pad];
    f.stamp_ns = stamp;
    f.sequence = sequence_;
    for (int i = 0; i < kTexels; ++i) {
      const int k = idx_[pad][i];
      f.raw[i] = calibrate_texel(texels_[k], tare_[k], cfg_.newton_per_count);
    }
  }
  newest_.publish(pair);
  if (health_.state() != LineState::kOk) health_.set(LineState::kOk, "");
  ready_ = true;
}

bool DsaReader::command(std::uint8_t id, std::span<const std::uint8_t> payload, std::span<std::uint8_t> reply,
                        std::size_t& reply_len, double timeout_s) {
  std::uint8_t pkt[kMaxPacketBytes];
  const std::size_t n = encode_packet(id, payload, pkt);
  awaited_id_ = id;
  reply_seen_ = false;
  if (!line_->write_all(std::span<const std::uint8_t>(pkt, n), 200)) return false;
  const std::int64_t end = clock_.now_ns() + s_to_ns(timeout_s);
  while (!reply_seen_ && line_ && clock_.now_ns() < end && !stop_) pump(10);
  awaited_id_ = 0xFF;
  if (!reply_seen_) return false;
  reply_len = std::min(reply_len_, reply.size());
  std::memcpy(reply.data(), reply_.data(), reply_len);
  return true;
}

bool DsaReader::open_and_configure() {
  std::string why;
  auto fail = [&](const char* reason) {
    last_error_ = reason;
    if (health_.state() == LineState::kOk) health_.set(LineState::kFault, reason);
    return false;
  };
  line_ = open_byte_stream(cfg_.dsa_port, why);
  if (!line_) return fail("tactile: cannot open the DSA line");
  parser_.reset();
  streaming_ = false;
  std::uint8_t r[kMaxPayload];
  std::size_t len = 0;
  // Stop any push left from an earlier program, waiting out the boot (silent ~8 s, then it
  // answers): tries of 3 s, like SDHLib, within boot_wait_s.
  const std::uint8_t stop_payload[3] = {0, 0, 0};
  const std::int64_t boot_end = clock_.now_ns() + s_to_ns(std::max(cfg_.boot_wait_s, 0.5));
  bool answered = false;
  while (!answered && clock_.now_ns() < boot_end && line_ && !stop_) {
    answered = command(kAcquisition, stop_payload, r, len, 3.0) && len == 2 && get_u16(r) == kSuccess;
  }
  if (!answered) return fail("tactile: the DSACON32m does not answer");
  // Drain what was queued (frames pushed before the stop arrived).
  for (int i = 0; i < 5 && line_; ++i) pump(20);
  if (!line_) return fail("tactile: the line closed during start-up");
  if (!command(kControllerInfo, {}, r, len, 0.5) || len != 18) return fail("tactile: no controller info");
  if (!command(kSensorInfo, {}, r, len, 0.5) || len != 12 || get_u16(r + 2) < kMatrices) {
    return fail("tactile: the sensor reports fewer than six matrices");
  }
  for (const int m : {cfg_.left_matrix, cfg_.right_matrix}) {
    const std::uint8_t which = static_cast<std::uint8_t>(m);
    MatrixInfo mi;
    if (!command(kMatrixInfo, std::span<const std::uint8_t>(&which, 1), r, len, 0.5) ||
        !decode_matrix_info(std::span<const std::uint8_t>(r, len), mi)) {
      return fail("tactile: no matrix info");
    }
    if (mi.cells_x != kDistalCellsX || mi.cells_y != kDistalCellsY) {
      return fail("tactile: a configured matrix is not a 6 x 13 distal pad");
    }
  }
  std::uint8_t threshold[2];
  put_u16(threshold, static_cast<std::uint16_t>(cfg_.threshold_counts));
  if (!command(kSetThreshold, threshold, r, len, 0.5) || len != 2 || get_u16(r) != kSuccess) {
    return fail("tactile: the threshold was refused");
  }
  std::uint8_t sens[6] = {1u << 1, 0, 0, 0, 0, 0};  // all matrices, not persistent
  const float s = static_cast<float>(cfg_.sensitivity);
  std::memcpy(sens + 2, &s, 4);
  if (!command(kSetSensitivity, sens, r, len, 0.5) || len != 2 || get_u16(r) != kSuccess) {
    return fail("tactile: the sensitivity was refused");
  }
  const std::uint8_t push[3] = {kAcquireFlag | kRleFlag, 1, 0};  // rate > 0: push at the top rate
  if (!command(kAcquisition, push, r, len, 0.5) || len != 2 || get_u16(r) != kSuccess) {
    return fail("tactile: push mode was refused");
  }
  last_good_frame_ns_ = clock_.now_ns();
  error_score_ = 0;
  streaming_ = true;
  return true;
}

}  // namespace telemanip::devices
