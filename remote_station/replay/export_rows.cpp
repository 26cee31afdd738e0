#include "export_rows.hpp"

#include <fmt/format.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <nlohmann/json.hpp>

#include "telemanip/common/config_error.hpp"
#include "telemanip/recording/mcap_reader.hpp"

namespace telemanip::remote {

namespace {

using nlohmann::json;

void write_new_file(const std::string& path, const std::string& text, std::vector<std::string>& written) {
  if (std::filesystem::exists(path)) throw ConfigError(path + " exists: --export never overwrites");
  std::ofstream out(path, std::ios::binary);
  out << text;
  if (!out) throw ConfigError(path + ": cannot be written");
  written.push_back(path);
}

// One row as the CSV recorder writes it: {:.9g}, "nan" for a value the message left out.
void append_row(std::string& csv, const json& row, const std::vector<std::string>& columns) {
  for (std::size_t i = 0; i < columns.size(); ++i) {
    if (i) csv += ',';
    const auto it = row.find(columns[i]);
    if (it == row.end() || !it->is_number()) {
      csv += "nan";
    } else {
      fmt::format_to(std::back_inserter(csv), "{:.9g}", it->get<double>());
    }
  }
  csv += '\n';
}

}  // namespace

std::vector<std::string> export_rows(const std::string& recording, const std::string& dir) {
  std::map<std::string, std::vector<std::string>> rows;  // "local", "remote" -> JSON messages
  const auto summary = recording::read_mcap(
      recording,
      [&](const recording::McapMessageView& m) {
        if (m.channel.topic == "/local" || m.channel.topic == "/remote")
          rows[m.channel.topic.substr(1)].emplace_back(m.data);
      },
      true);
  if (rows.empty()) throw ConfigError(recording + ": no /local or /remote rows to export");
  std::filesystem::create_directories(dir);
  std::vector<std::string> written;
  for (const auto& [station, messages] : rows) {
    const std::string schema_text = recording::metadata_value(summary, "run", station + "_schema");
    const json schema = json::parse(schema_text, nullptr, false);
    if (schema.is_discarded() || !schema.contains("columns"))
      throw ConfigError(recording + ": the " + station + " schema is missing from the run metadata");
    std::vector<std::string> columns;
    for (const auto& c : schema["columns"]) columns.push_back(c["name"].get<std::string>());
    std::string csv;
    for (std::size_t i = 0; i < columns.size(); ++i) csv += (i ? "," : "") + columns[i];
    csv += '\n';
    for (const auto& m : messages) append_row(csv, json::parse(m), columns);
    write_new_file(dir + "/" + station + ".csv", csv, written);
    write_new_file(dir + "/" + station + "_schema.json", schema_text, written);
  }
  const auto it = summary.metadata.find("summaries");
  if (it != summary.metadata.end())
    for (const auto& [name, text] : it->second) write_new_file(dir + "/" + name, text, written);
  return written;
}

}  // namespace telemanip::remote
