#pragma once
// Telemetry to CSV without touching the loop's timing: push() copies one row of doubles
// into a preallocated single-producer/single-consumer ring (no allocation, no lock, no I/O);
// a writer thread formats and writes rows off the loop thread. If the ring ever fills, the
// row is counted in dropped_rows() instead of blocking the loop. The writer flushes after
// every drain (every 20 ms at most), so a kill -9 loses at most the rows of the last ~100 ms
// and one partial last line. Every write, flush and close is checked; failures are counted in
// write_errors(). The virtual-time runner uses the synchronous mode (rows written in push
// order, deterministic).
#include <atomic>
#include <cstdint>
#include <cstdio>
#include <span>
#include <string>
#include <thread>
#include <vector>

namespace telemanip {

// Sees every row as it is written to the CSV, on the writer's side (the writer thread, or the
// pushing thread in synchronous mode), never on the loop: a recording (--record) takes the
// same rows the CSV gets, through the same ring.
class RowTap {
 public:
  virtual ~RowTap() = default;
  virtual void on_row(std::span<const double> row) = 0;
};

class CsvRecorder {
 public:
  enum class Mode { kBackgroundThread, kSynchronous };

  // Opens path and writes the header line; throws ConfigError if the file cannot be created.
  CsvRecorder(const std::string& path, std::vector<std::string> columns, Mode mode = Mode::kBackgroundThread,
              std::size_t capacity_rows = 1 << 15);
  ~CsvRecorder();
  CsvRecorder(const CsvRecorder&) = delete;
  CsvRecorder& operator=(const CsvRecorder&) = delete;

  std::size_t columns() const { return columns_.size(); }
  // Set before the first push(); the tap must outlive close().
  void set_tap(RowTap* tap) { tap_.store(tap, std::memory_order_release); }
  // values.size() must equal columns(). Hot-path safe.
  void push(std::span<const double> values);
  // Writes every pushed row and closes the file; idempotent. False if any write failed.
  bool close();

  std::uint64_t written_rows() const { return written_.load(); }
  std::uint64_t dropped_rows() const { return dropped_.load(); }
  std::uint64_t write_errors() const { return write_errors_.load(); }
  const std::string& path() const { return path_; }

 private:
  void writer_main();
  std::size_t drain();
  void write_row(const double* row);

  void flush();

  std::string path_;
  std::vector<std::string> columns_;
  Mode mode_;
  std::FILE* file_ = nullptr;
  std::vector<double> ring_;
  std::size_t capacity_rows_;
  std::atomic<std::uint64_t> head_{0};  // next row the producer writes
  std::atomic<std::uint64_t> tail_{0};  // next row the consumer reads
  std::atomic<std::uint64_t> written_{0};
  std::atomic<std::uint64_t> dropped_{0};
  std::atomic<std::uint64_t> write_errors_{0};
  std::atomic<bool> closing_{false};
  std::thread writer_;
  std::string line_;
  std::atomic<RowTap*> tap_{nullptr};  // the writer thread is already running when it is set
};

}  // namespace telemanip
