#include "telemanip/recording/mcap_recording.hpp"

#include <fmt/format.h>

#include <chrono>
#include <cmath>
#include <fstream>
#include <iterator>

#include "telemanip/common/build_info.hpp"
#include "telemanip/common/config_error.hpp"
#include "telemanip/common/json_fields.hpp"

#include <cstdio>

namespace telemanip::recording {

std::string row_json_schema(std::span<const ColumnSpec> columns) {
  std::string s = R"({"type":"object","properties":{)";
  for (std::size_t i = 0; i < columns.size(); ++i) {
    if (i) s += ',';
    append_json_string(s, columns[i].name);
    s += R"(:{"type":"number","description":)";
    std::string d(columns[i].meaning);
    d += " [";
    d += columns[i].unit;
    d += "]";
    for (std::size_t k = 0; k < columns[i].levels.size(); ++k) {
      d += k == 0 ? " " : ", ";
      d += std::to_string(k) + " = " + std::string(columns[i].levels[k]);
    }
    append_json_string(s, d);
    s += '}';
  }
  s += "}}";
  return s;
}

class McapRecording::Rows final : public RowTap {
 public:
  Rows(McapRecording& rec, std::uint16_t channel, std::span<const ColumnSpec> columns)
      : rec_(rec), channel_(channel), names_(columns.begin(), columns.end()) {}
  void on_row(std::span<const double> row) override {
    json_.clear();
    json_ += '{';
    bool first = true;
    for (std::size_t i = 0; i < row.size() && i < names_.size(); ++i) {
      if (!std::isfinite(row[i])) continue;  // JSON has no NaN, and the schema has no nulls
      if (!first) json_ += ',';
      first = false;
      append_json_string(json_, names_[i].name);
      fmt::format_to(std::back_inserter(json_), ":{:.9g}", row[i]);
    }
    json_ += '}';
    const double t_s = row.empty() || !std::isfinite(row[0]) ? 0.0 : row[0];
    const auto t_ns = static_cast<std::uint64_t>(std::llround(std::max(t_s, 0.0) * 1e9));
    const std::lock_guard<std::mutex> lock(rec_.mutex_);
    rec_.publish(channel_, sequence_++, t_ns, json_);
  }

 private:
  McapRecording& rec_;
  std::uint16_t channel_;
  std::vector<ColumnSpec> names_;
  std::string json_;
  std::uint32_t sequence_ = 0;
};

struct McapRecording::Events {
  std::string name;
  EventQueue queue;
  struct Channel {
    EventChannel spec;
    std::uint16_t id;
    std::uint32_t sequence = 0;
  };
  std::vector<Channel> channels;
  JsonFields json{JsonFields::Mode::kMessage};
  Events(std::string n, EventQueue::FullPolicy policy, std::size_t capacity)
      : name(std::move(n)), queue(capacity, policy) {}
};

McapRecording::McapRecording(const std::string& path, ChannelSink* live)
    : sink_(path.empty() ? nullptr : std::make_unique<FileSink>(path)),
      writer_(sink_ ? std::make_unique<McapWriter>(*sink_) : nullptr),
      live_(live) {}

std::uint16_t McapRecording::add_channel(const std::string& topic, const std::string& schema_name,
                                         std::string_view schema) {
  const auto id = static_cast<std::uint16_t>(file_channel_.size() + 1);
  std::uint16_t in_file = 0;
  if (writer_) {
    const auto s = writer_->add_schema(schema_name, "jsonschema",
                                       {reinterpret_cast<const std::uint8_t*>(schema.data()), schema.size()});
    in_file = writer_->add_channel(s, topic, "json");
  }
  file_channel_.push_back(in_file);
  if (live_) live_->add_channel(id, topic, schema_name, schema);
  return id;
}

void McapRecording::publish(std::uint16_t channel, std::uint32_t sequence, std::uint64_t log_time_ns,
                            std::string_view json) {
  ++messages_;
  if (writer_)
    writer_->write_message(file_channel_[channel - 1u], sequence, log_time_ns, log_time_ns,
                           {reinterpret_cast<const std::uint8_t*>(json.data()), json.size()});
  if (live_) live_->message(channel, log_time_ns, json);
}

McapRecording::~McapRecording() {
  close();
}

EventQueue& McapRecording::add_events(const std::string& name, std::vector<EventChannel> channels,
                                      EventQueue::FullPolicy policy, std::size_t capacity_bytes) {
  auto ev = std::make_unique<Events>(name, policy, capacity_bytes);
  {
    const std::lock_guard<std::mutex> lock(mutex_);
    JsonFields schema(JsonFields::Mode::kSchema);
    for (auto& spec : channels) {
      schema.clear();
      spec.describe({}, schema);
      const auto id = add_channel(spec.topic, spec.schema_name, schema.finish());
      ev->channels.push_back({std::move(spec), id});
    }
    events_.push_back(std::move(ev));
  }
  if (!drainer_.joinable()) drainer_ = std::thread([this] { drain_main(); });
  const std::lock_guard<std::mutex> lock(mutex_);
  return events_.back()->queue;
}

void McapRecording::drain_main() {
  while (!stop_.load(std::memory_order_acquire)) {
    drain_events();
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
}

// Each record into every channel that takes it; the message's sequence counts per channel and
// its log time is the record's own (the station's clock).
void McapRecording::drain_events() {
  const std::lock_guard<std::mutex> lock(mutex_);
  for (auto& ev : events_) {
    ev->queue.drain([&](std::uint16_t kind, std::span<const std::uint8_t> bytes) {
      const auto t = static_cast<std::uint64_t>(std::max<std::int64_t>(event_time_ns(bytes), 0));
      for (auto& ch : ev->channels) {
        if (ch.spec.kind != kind) continue;
        ev->json.clear();
        if (!ch.spec.describe(bytes, ev->json)) continue;
        publish(ch.id, ch.sequence++, t, ev->json.finish());
      }
    });
  }
}

RowTap& McapRecording::add_rows(const std::string& topic, std::span<const ColumnSpec> columns) {
  const std::lock_guard<std::mutex> lock(mutex_);
  const auto c = add_channel(topic, "telemanip" + topic, row_json_schema(columns));
  rows_.push_back(std::make_unique<Rows>(*this, c, columns));
  return *rows_.back();
}

void McapRecording::add_metadata(const std::string& name, const KeyValues& entries) {
  const std::lock_guard<std::mutex> lock(mutex_);
  if (writer_) writer_->write_metadata(name, entries);
}

bool McapRecording::close() {
  stop_.store(true, std::memory_order_release);
  if (drainer_.joinable()) drainer_.join();
  drain_events();
  const std::lock_guard<std::mutex> lock(mutex_);
  return writer_ ? writer_->close() : true;
}

McapCounts McapRecording::counts() const {
  const std::lock_guard<std::mutex> lock(mutex_);
  if (writer_) return writer_->counts();
  McapCounts c;
  c.messages = messages_;
  return c;
}

namespace {
std::string file_text(const std::string& path) {
  std::ifstream in(path);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}
}  // namespace

std::unique_ptr<McapRecording> open_recording(const std::string& path, ChannelSink* live) {
  return path.empty() && live == nullptr ? nullptr : std::make_unique<McapRecording>(path, live);
}

void record_rows(McapRecording* recording, const std::string& program, std::span<const RecordedRows> sources,
                 const KeyValues& options) {
  if (recording == nullptr) return;
  KeyValues run = {{"program", program}, {"build_commit", build_commit()}};
  for (const auto& src : sources) {
    src.csv.set_tap(&recording->add_rows(src.topic, src.columns));
    run.emplace_back(src.topic.substr(1) + "_schema", file_text(src.schema_path));
  }
  recording->add_metadata("run", run);
  recording->add_metadata("options", options);
}

EventQueue* record_events(McapRecording* recording, const std::string& name, std::vector<EventChannel> channels,
                          EventQueue::FullPolicy policy) {
  return recording == nullptr ? nullptr : &recording->add_events(name, std::move(channels), policy);
}

void record_summaries(McapRecording* recording, std::span<const std::string> summary_paths) {
  if (recording == nullptr) return;
  KeyValues entries;
  for (const auto& p : summary_paths) entries.emplace_back(p.substr(p.find_last_of('/') + 1), file_text(p));
  recording->add_metadata("summaries", entries);
}

int close_station_recording(const char* program, McapRecording* recording, const std::string& path,
                            const std::string& summary_path, int rc) {
  record_summaries(recording, std::span<const std::string>(&summary_path, 1));
  if (recording == nullptr || recording->close()) return rc;
  std::fprintf(stderr, "%s: writing the recording %s failed\n", program, path.c_str());
  return kExitRunFailed;
}

}  // namespace telemanip::recording
