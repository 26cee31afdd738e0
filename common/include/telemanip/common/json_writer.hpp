#pragma once
// Minimal JSON object builder for run summaries (set-up/teardown code only).
#include <cstdint>
#include <string>
#include <vector>

namespace telemanip {

class JsonObject {
 public:
  JsonObject& add(const std::string& key, double value);
  JsonObject& add(const std::string& key, std::int64_t value);
  JsonObject& add(const std::string& key, std::uint64_t value);
  JsonObject& add(const std::string& key, int value) { return add(key, static_cast<std::int64_t>(value)); }
  JsonObject& add(const std::string& key, bool value);
  JsonObject& add(const std::string& key, const std::string& value);
  JsonObject& add(const std::string& key, const char* value) { return add(key, std::string(value)); }
  JsonObject& add(const std::string& key, const JsonObject& value);
  JsonObject& add(const std::string& key, const std::vector<double>& values);  // a JSON array
  std::string str(int indent = 0) const;

 private:
  std::vector<std::pair<std::string, std::string>> fields_;  // key, rendered value
  std::vector<std::pair<std::string, JsonObject>> children_;
  std::vector<std::pair<std::string, int>> order_;  // key, 0 = field, 1 = child
};

class LatencyHistogram;
// {"ticks", "lateness_p50_us", "lateness_p99_us", "lateness_p999_us", "lateness_max_us", "overruns"}
JsonObject loop_lateness_json(const LatencyHistogram& lateness, std::uint64_t overruns);

// Writes text to path atomically (temp file + rename) so a crash never leaves half a file.
void write_text_file_atomically(const std::string& path, const std::string& text);

}  // namespace telemanip
