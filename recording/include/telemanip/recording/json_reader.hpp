#pragma once
// The reading side of JsonFields: the same visit_fields() that wrote a record's JSON message
// assigns its fields back from the parsed message (telemanip_replay). A number the writer left
// out (it was not finite) reads back as NaN; any other missing field, or one of the wrong type,
// is counted in missing() and leaves the member as it was.
#include <cmath>
#include <cstdint>
#include <span>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>

#include "telemanip/common/json_fields.hpp"

namespace telemanip::recording {

class JsonReader {
 public:
  explicit JsonReader(const nlohmann::json& root) { stack_.push_back(&root); }
  explicit JsonReader(nlohmann::json&&) = delete;  // it keeps a pointer: the message must outlive it

  JsonFields::Mode mode() const { return JsonFields::Mode::kMessage; }
  std::size_t missing() const { return missing_; }

  void number(std::string_view name, double& v, std::string_view, std::string_view) {
    const auto* j = find(name);
    if (j == nullptr) {
      v = NAN;
    } else if (j->is_number()) {
      v = j->get<double>();
    } else {
      ++missing_;
    }
  }
  template <typename T>
  void integer(std::string_view name, T& v, std::string_view) {
    if (const auto* j = find(name); j != nullptr && j->is_number_integer()) {
      v = j->get<T>();
    } else {
      ++missing_;
    }
  }
  template <typename T>
  void unsigned_integer(std::string_view name, T& v, std::string_view m) {
    integer(name, v, m);
  }
  template <typename E>
  void enumeration(std::string_view name, E& v, std::string_view) {
    if (const auto* j = find(name); j != nullptr && j->is_number_integer()) {
      v = static_cast<E>(j->get<std::int64_t>());
    } else {
      ++missing_;
    }
  }
  void boolean(std::string_view name, bool& v, std::string_view) {
    if (const auto* j = find(name); j != nullptr && j->is_boolean()) {
      v = j->get<bool>();
    } else {
      ++missing_;
    }
  }
  void integers(std::string_view name, std::span<std::uint16_t> v, std::string_view) {
    const auto* j = find(name);
    if (j == nullptr || !j->is_array() || j->size() != v.size()) {
      ++missing_;
      return;
    }
    for (std::size_t i = 0; i < v.size(); ++i) v[i] = (*j)[i].get<std::uint16_t>();
  }
  void begin(std::string_view name, std::string_view) {
    const auto* j = find(name);
    if (j == nullptr || !j->is_object()) {
      ++missing_;
      stack_.push_back(&empty_);
    } else {
      stack_.push_back(j);
    }
  }
  void end() {
    if (stack_.size() > 1) stack_.pop_back();
  }

 private:
  const nlohmann::json* find(std::string_view name) const {
    const auto& o = *stack_.back();
    if (!o.is_object()) return nullptr;
    const auto it = o.find(name);
    return it == o.end() ? nullptr : &*it;
  }
  std::vector<const nlohmann::json*> stack_;
  const nlohmann::json empty_ = nlohmann::json::object();
  std::size_t missing_ = 0;
};

}  // namespace telemanip::recording
