#pragma once
// One description of a record's fields gives both its JSON message and its jsonschema, so the
// two cannot disagree: a record type's describe(record, fields) names each field with its
// type, unit and meaning; in kSchema mode the calls build the schema ("type": "object" at
// every level, no nulls, no unions, no $ref: what Lichtblick and Foxglove accept), in kMessage
// mode the values. A non-finite number is left out of the message (JSON has no NaN, and the
// schema no nulls). Runs on a recorder's thread: it allocates (into a buffer it reuses).
#include <cstdint>
#include <span>
#include <string>
#include <string_view>

namespace telemanip {

class JsonFields {
 public:
  enum class Mode { kSchema, kMessage };
  explicit JsonFields(Mode mode) : mode_(mode) { clear(); }

  // Starts a new message (or schema) in the reused buffer.
  void clear();
  Mode mode() const { return mode_; }

  JsonFields& number(std::string_view name, double v, std::string_view unit, std::string_view meaning);
  JsonFields& integer(std::string_view name, std::int64_t v, std::string_view meaning);
  JsonFields& unsigned_integer(std::string_view name, std::uint64_t v, std::string_view meaning);
  template <typename E>
  JsonFields& enumeration(std::string_view name, E v, std::string_view meaning) {
    return integer(name, static_cast<std::int64_t>(v), meaning);
  }
  JsonFields& boolean(std::string_view name, bool v, std::string_view meaning);
  JsonFields& text(std::string_view name, std::string_view v, std::string_view meaning);
  JsonFields& numbers(std::string_view name, std::span<const double> v, std::string_view unit,
                      std::string_view meaning);  // non-finite entries written as 0 and flagged in meaning
  JsonFields& integers(std::string_view name, std::span<const std::uint16_t> v, std::string_view meaning);
  // Bytes as a base64 string, "contentEncoding": "base64" in the schema (how Foxglove's JSON
  // schemas carry bytes, e.g. foxglove.RawImage's data).
  JsonFields& base64(std::string_view name, std::span<const std::uint8_t> v, std::string_view meaning);
  // A nested object: begin(name, meaning) ... end().
  JsonFields& begin(std::string_view name, std::string_view meaning);
  JsonFields& end();

  // The finished JSON text (closes the outer object).
  std::string_view finish();

 private:
  void key(std::string_view name);
  template <typename I>
  JsonFields& whole_number(std::string_view name, I v, std::string_view meaning);
  void schema_field(std::string_view name, std::string_view type, std::string_view description,
                    std::string_view items = {}, std::string_view content_encoding = {});

  Mode mode_;
  std::string out_;
  int depth_ = 0;
  bool first_[16] = {};  // per nesting level: no field written yet
};

void append_json_string(std::string& out, std::string_view s);

}  // namespace telemanip
