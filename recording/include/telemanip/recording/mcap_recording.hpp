#pragma once
// --record FILE.mcap: a run's telemetry rows as MCAP channels, one per CSV (/local, /remote),
// each row one JSON message whose schema (jsonschema, "type": "object" at every level, no
// nulls, no unions, no $ref: what Lichtblick and Foxglove accept) comes from the row's own
// column definitions; a non-finite value is left out of its message. The log time is the
// row's t_s. The run's schemas (options, object, build commit) go in as a metadata record.
// It taps the CSV recorders (RowTap), so it runs on their writer threads and the 1 kHz loops
// never see it; the two taps share the writer under a mutex (not a loop's). Rows the CSV ring
// dropped are missing here too, and counted there.
//
// The stations' events (the datagrams, the Checker's iterations, the device at 1 kHz: see
// remote_events.hpp, local_events.hpp) come through an EventQueue of each station's own,
// which the 1 kHz loop fills without waiting and a helper thread of the recording drains
// every 10 ms into the channels the station names. A full queue loses the record and counts
// it (the station's summary: recording.events_dropped).
#include <atomic>
#include <memory>
#include <mutex>
#include <span>
#include <string>
#include <thread>
#include <vector>

#include "telemanip/common/event_channel.hpp"

#include "telemanip/common/csv_recorder.hpp"
#include "telemanip/common/telemetry_schema.hpp"
#include "telemanip/recording/mcap_writer.hpp"

namespace telemanip::recording {

// The run's streams: into an MCAP file (--record) and into live sinks (--foxglove), the same
// channels, schemas and messages for both. Without a path it writes no file and only feeds
// its sinks.
class McapRecording {
 public:
  // Throws ConfigError naming the file when it cannot be created (it is never overwritten).
  explicit McapRecording(const std::string& path, ChannelSink* live = nullptr);
  ~McapRecording();
  McapRecording(const McapRecording&) = delete;
  McapRecording& operator=(const McapRecording&) = delete;

  // A channel for rows of these columns (the first is t_s [s]); tap the CSV recorder with it.
  RowTap& add_rows(const std::string& topic, std::span<const ColumnSpec> columns);
  void add_metadata(const std::string& name, const KeyValues& entries);
  // A station's events: a queue it pushes into from its loop, and the channels its records
  // become. kWait only for the virtual-time runner (no deadline; the recording is then whole).
  EventQueue& add_events(const std::string& name, std::vector<EventChannel> channels,
                         EventQueue::FullPolicy policy = EventQueue::FullPolicy::kDrop,
                         std::size_t capacity_bytes = std::size_t{1} << 22);
  // After the CSV recorders are closed and the loops stopped: the last events, the summary
  // and the footer. False if a write failed.
  bool close();
  McapCounts counts() const;

 private:
  class Rows;
  struct Events;
  void drain_main();
  void drain_events();
  // Under mutex_: a channel in the file and the sink, and a message to both.
  std::uint16_t add_channel(const std::string& topic, const std::string& schema_name, std::string_view schema);
  void publish(std::uint16_t channel, std::uint32_t sequence, std::uint64_t log_time_ns, std::string_view json);

  std::unique_ptr<FileSink> sink_;
  mutable std::mutex mutex_;
  std::unique_ptr<McapWriter> writer_;
  ChannelSink* live_;
  std::vector<std::uint16_t> file_channel_;  // our channel id - 1 -> the file's
  std::uint64_t messages_ = 0;
  std::vector<std::unique_ptr<Rows>> rows_;
  std::vector<std::unique_ptr<Events>> events_;
  std::atomic<bool> stop_{false};
  std::thread drainer_;
};

// --record and --foxglove: nullptr when path is empty and there is no live sink. Open it
// before the CSV recorders that will tap into it, so that it outlives them (their writer
// threads call it until they are closed).
std::unique_ptr<McapRecording> open_recording(const std::string& path, ChannelSink* live = nullptr);

// One CSV a recording taps: its rows as `topic`, and its schema file (options, object).
struct RecordedRows {
  std::string topic;  // "/local", "/remote"
  std::span<const ColumnSpec> columns;
  CsvRecorder& csv;
  std::string schema_path;
};

// Taps each CSV recorder and writes the "run" metadata record: the program, the build commit
// and each schema file's text (as "<topic without its slash>_schema"); and the "options" record:
// the program's resolved options (OptionTable::resolved()). Nothing when recording is null. The
// stations record one CSV, the runner both.
void record_rows(McapRecording* recording, const std::string& program, std::span<const RecordedRows> sources,
                 const KeyValues& options);

// Each summary file's text as the "summaries" metadata (key: the file's name), so that a
// recording carries what the run folder does (telemanip_replay --export writes it back).
void record_summaries(McapRecording* recording, std::span<const std::string> summary_paths);

// After finish_run(rc): records the station's summary, then closes its recording (if any) once
// its CSV recorder is closed; a failed write makes the exit code kExitRunFailed, with one line
// naming the file.
int close_station_recording(const char* program, McapRecording* recording, const std::string& path,
                            const std::string& summary_path, int rc);

// --record on a station: its events' queue in the recording (nullptr without one).
EventQueue* record_events(McapRecording* recording, const std::string& name, std::vector<EventChannel> channels,
                          EventQueue::FullPolicy policy = EventQueue::FullPolicy::kDrop);

// The jsonschema of a row's JSON message (for the tests and the layout).
std::string row_json_schema(std::span<const ColumnSpec> columns);

}  // namespace telemanip::recording
