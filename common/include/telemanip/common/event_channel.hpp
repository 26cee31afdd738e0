#pragma once
// What a station's event records become in a recording: one channel per stream. A record kind
// (pushed into an EventQueue) can feed several channels (a Checker iteration is its tactile
// frames, its joints and its decision); describe() writes one channel's view of a record into
// JsonFields, or returns false to leave this record out of the channel (a grasp state channel
// that only takes changes). Called with an empty record in kSchema mode, it describes the
// schema. Every record type starts with its log time, std::int64_t t_ns, on the station's
// clock (the same clock as the CSV rows' t_s).
#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "telemanip/common/event_queue.hpp"
#include "telemanip/common/json_fields.hpp"
#include "telemanip/common/json_writer.hpp"

namespace telemanip {

struct EventChannel {
  std::uint16_t kind = 0;
  std::string topic;        // "/remote/decision"
  std::string schema_name;  // "telemanip.remote.Decision"
  bool (*describe)(std::span<const std::uint8_t> record, JsonFields& fields) = nullptr;
};

// A record of type T from a queue's bytes; a default T when bytes is empty (schema mode).
template <typename T>
T event_record(std::span<const std::uint8_t> bytes) {
  return bytes.empty() ? T{} : EventQueue::as<T>(bytes);
}

// The log time of any record (its first field).
inline std::int64_t event_time_ns(std::span<const std::uint8_t> bytes) {
  return bytes.size() >= sizeof(std::int64_t) ? EventQueue::as<std::int64_t>(bytes) : 0;
}

// One producer's queue and its channels, as a station hands them to a recording.
struct EventSource {
  std::string name;  // "remote", "local": the summary's key
  EventQueue* queue = nullptr;
  std::vector<EventChannel> channels;
};

// Where a run's telemetry streams go besides the MCAP file: a live viewer (--foxglove). Called
// on the recording's threads (its drain thread, the CSV writers'), never on a loop, one call at
// a time; a sink copies what it needs and returns. Channels are announced before their messages.
class ChannelSink {
 public:
  virtual ~ChannelSink() = default;
  virtual void add_channel(std::uint16_t id, const std::string& topic, const std::string& schema_name,
                           std::string_view jsonschema) = 0;
  virtual void message(std::uint16_t id, std::uint64_t log_time_ns, std::string_view json) = 0;
};

// A station summary's "recording" block: {"events_pushed", "events_dropped", "events_waited"}.
inline JsonObject recording_json(const EventQueue& q) {
  JsonObject o;
  o.add("events_pushed", q.pushed()).add("events_dropped", q.dropped()).add("events_waited", q.waited());
  return o;
}

}  // namespace telemanip
