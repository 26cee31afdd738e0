#pragma once
// Little-endian field writer/reader over a byte span, independent of host byte order.
#include <bit>
#include <cstdint>
#include <span>

namespace telemanip::protocol {

class ByteWriter {
 public:
  explicit ByteWriter(std::span<std::uint8_t> out) : out_(out) {}
  void u8(std::uint8_t v) { out_[pos_++] = v; }
  void u16(std::uint16_t v) { uint_le(v, 2); }
  void u64(std::uint64_t v) { uint_le(v, 8); }
  void i64(std::int64_t v) { uint_le(static_cast<std::uint64_t>(v), 8); }
  void f64(double v) { uint_le(std::bit_cast<std::uint64_t>(v), 8); }
  void bytes(std::span<const std::uint8_t> v) {
    for (std::uint8_t b : v) out_[pos_++] = b;
  }
  std::size_t position() const { return pos_; }

 private:
  void uint_le(std::uint64_t v, int bytes) {
    for (int i = 0; i < bytes; ++i) out_[pos_++] = static_cast<std::uint8_t>(v >> (8 * i));
  }
  std::span<std::uint8_t> out_;
  std::size_t pos_ = 0;
};

class ByteReader {
 public:
  explicit ByteReader(std::span<const std::uint8_t> in, std::size_t start = 0) : in_(in), pos_(start) {}
  std::uint8_t u8() { return in_[pos_++]; }
  std::uint16_t u16() { return static_cast<std::uint16_t>(uint_le(2)); }
  std::uint64_t u64() { return uint_le(8); }
  std::int64_t i64() { return static_cast<std::int64_t>(uint_le(8)); }
  double f64() { return std::bit_cast<double>(uint_le(8)); }
  void bytes(std::span<std::uint8_t> out) {
    for (std::uint8_t& b : out) b = in_[pos_++];
  }

 private:
  std::uint64_t uint_le(int bytes) {
    std::uint64_t v = 0;
    for (int i = 0; i < bytes; ++i) v |= static_cast<std::uint64_t>(in_[pos_++]) << (8 * i);
    return v;
  }
  std::span<const std::uint8_t> in_;
  std::size_t pos_;
};

}  // namespace telemanip::protocol
