#pragma once
#include <cstdint>
#include <span>
#include <string>

#include <fmt/format.h>

inline std::string hexify(std::span<const std::uint8_t> bytes) {
  std::string out;
  for (auto b : bytes) out += fmt::format("{:02x}", b);
  return out;
}
