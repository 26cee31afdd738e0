#include "telemanip/common/csv_recorder.hpp"

#include <chrono>
#include <cmath>
#include <cstring>

#include <fmt/format.h>

#include "telemanip/common/config_error.hpp"
#include "telemanip/common/realtime.hpp"

namespace telemanip {

CsvRecorder::CsvRecorder(const std::string& path, std::vector<std::string> columns, Mode mode,
                         std::size_t capacity_rows)
    : path_(path), columns_(std::move(columns)), mode_(mode), capacity_rows_(capacity_rows) {
  file_ = std::fopen(path.c_str(), "w");
  if (!file_) throw ConfigError("cannot create " + path + ": " + std::strerror(errno));
  std::string header;
  for (std::size_t i = 0; i < columns_.size(); ++i) header += (i ? "," : "") + columns_[i];
  header += '\n';
  if (std::fwrite(header.data(), 1, header.size(), file_) != header.size()) write_errors_.fetch_add(1);
  line_.reserve(columns_.size() * 24);
  if (mode_ == Mode::kBackgroundThread) {
    ring_.assign(capacity_rows_ * columns_.size(), 0.0);
    writer_ = std::thread([this] { writer_main(); });
  }
}

CsvRecorder::~CsvRecorder() {
  close();
}

void CsvRecorder::push(std::span<const double> values) {
  if (values.size() != columns_.size() || file_ == nullptr) {
    dropped_.fetch_add(1);
    return;
  }
  if (mode_ == Mode::kSynchronous) {
    write_row(values.data());
    return;
  }
  const std::uint64_t head = head_.load(std::memory_order_relaxed);
  if (head - tail_.load(std::memory_order_acquire) >= capacity_rows_) {
    dropped_.fetch_add(1, std::memory_order_relaxed);
    return;
  }
  std::memcpy(&ring_[(head % capacity_rows_) * columns_.size()], values.data(), values.size() * sizeof(double));
  head_.store(head + 1, std::memory_order_release);
}

void CsvRecorder::write_row(const double* row) {
  if (RowTap* tap = tap_.load(std::memory_order_acquire)) tap->on_row({row, columns_.size()});
  line_.clear();
  for (std::size_t i = 0; i < columns_.size(); ++i) {
    if (i) line_ += ',';
    if (std::isfinite(row[i])) {
      fmt::format_to(std::back_inserter(line_), "{:.9g}", row[i]);
    } else {
      line_ += "nan";
    }
  }
  line_ += '\n';
  if (std::fwrite(line_.data(), 1, line_.size(), file_) != line_.size()) {
    write_errors_.fetch_add(1, std::memory_order_relaxed);
    return;
  }
  written_.fetch_add(1, std::memory_order_relaxed);
}

std::size_t CsvRecorder::drain() {
  std::size_t n = 0;
  std::uint64_t tail = tail_.load(std::memory_order_relaxed);
  const std::uint64_t head = head_.load(std::memory_order_acquire);
  while (tail != head) {
    write_row(&ring_[(tail % capacity_rows_) * columns_.size()]);
    ++tail;
    ++n;
    tail_.store(tail, std::memory_order_release);
  }
  return n;
}

void CsvRecorder::flush() {
  if (std::fflush(file_) != 0) write_errors_.fetch_add(1, std::memory_order_relaxed);
}

void CsvRecorder::writer_main() {
  run_as_normal_thread();  // disk I/O never at the loop's real-time priority
  while (!closing_.load()) {
    if (drain() == 0) {
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    } else {
      flush();  // what is on disk is at most one drain behind
    }
  }
  drain();
}

bool CsvRecorder::close() {
  if (file_ == nullptr) return write_errors_.load() == 0;
  closing_.store(true);
  if (writer_.joinable()) writer_.join();
  flush();
  if (std::fclose(file_) != 0) write_errors_.fetch_add(1);
  file_ = nullptr;
  return write_errors_.load() == 0;
}

}  // namespace telemanip
