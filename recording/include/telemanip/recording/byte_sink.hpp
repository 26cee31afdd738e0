#pragma once
// Where a recording's bytes go: a file (the programs) or memory (the tests). A sink that fails
// stays failed; the writer reports it.
#include <cstdint>
#include <cstdio>
#include <span>
#include <string>
#include <vector>

namespace telemanip::recording {

class ByteSink {
 public:
  virtual ~ByteSink() = default;
  virtual bool write(std::span<const std::uint8_t> bytes) = 0;
  virtual bool flush() = 0;
};

class VectorSink final : public ByteSink {
 public:
  bool write(std::span<const std::uint8_t> bytes) override {
    data_.insert(data_.end(), bytes.begin(), bytes.end());
    return true;
  }
  bool flush() override { return true; }
  const std::vector<std::uint8_t>& data() const { return data_; }

 private:
  std::vector<std::uint8_t> data_;
};

// Throws ConfigError naming the file when it cannot be created (at start, never later).
class FileSink final : public ByteSink {
 public:
  explicit FileSink(const std::string& path);
  ~FileSink() override;
  FileSink(const FileSink&) = delete;
  FileSink& operator=(const FileSink&) = delete;
  bool write(std::span<const std::uint8_t> bytes) override;
  bool flush() override;

 private:
  std::FILE* file_ = nullptr;
  bool failed_ = false;
};

}  // namespace telemanip::recording
