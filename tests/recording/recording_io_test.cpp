// The recording's own read-back path: a record written through JsonFields reads back
// bit-exactly through JsonReader (what telemanip_replay relies on), the schema describes every
// field with a type and no nulls, and the MCAP reader reads what the writer wrote, through
// zstd chunks, and refuses a chunk whose CRC is wrong.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <iterator>
#include <limits>
#include <nlohmann/json.hpp>

#include "telemanip/common/config_error.hpp"
#include "telemanip/common/json_fields.hpp"
#include "telemanip/recording/json_reader.hpp"
#include "telemanip/recording/mcap_reader.hpp"
#include "telemanip/recording/mcap_writer.hpp"

namespace telemanip::recording {
namespace {

struct Sample {
  double x = 0.0, not_finite = NAN;
  std::int64_t t = 0;
  std::uint64_t big = 0;
  std::uint8_t level = 0;
  bool flag = false;
  std::array<std::uint16_t, 4> raw{};
};

template <typename V>
void visit(Sample& s, V& v) {
  v.number("x", s.x, "rad", "an angle");
  v.number("not_finite", s.not_finite, "N", "left out when not finite");
  v.integer("t", s.t, "a time [ns]");
  v.unsigned_integer("big", s.big, "a session id");
  v.integer("level", s.level, "a level");
  v.boolean("flag", s.flag, "a flag");
  v.begin("inner", "a nested object");
  v.integers("raw", s.raw, "texels");
  v.end();
}

TEST(JsonFields, ARecordReadsBackBitExactly) {
  Sample s{0.1 + 0.2, NAN, -1234567890123, std::numeric_limits<std::uint64_t>::max() - 5, 7, true, {1, 4095, 0, 9}};
  JsonFields w(JsonFields::Mode::kMessage);
  visit(s, w);
  const auto j = nlohmann::json::parse(w.finish());
  Sample back;
  back.x = 99;
  JsonReader r(j);
  visit(back, r);
  EXPECT_EQ(r.missing(), 0u);
  EXPECT_EQ(back.x, s.x);  // exact: the shortest text that reads back as the same double
  EXPECT_TRUE(std::isnan(back.not_finite));
  EXPECT_FALSE(j.contains("not_finite"));
  EXPECT_EQ(back.t, s.t);
  EXPECT_EQ(back.big, s.big);
  EXPECT_EQ(back.level, 7);
  EXPECT_TRUE(back.flag);
  EXPECT_EQ(back.raw, s.raw);
}

TEST(JsonFields, AMissingFieldIsCounted) {
  Sample back;
  const auto j = nlohmann::json::parse(R"({"x": 1.5, "inner": {}})");
  JsonReader r(j);
  visit(back, r);
  EXPECT_EQ(back.x, 1.5);
  EXPECT_EQ(r.missing(), 5u);  // t, big, level, flag, raw
}

TEST(JsonFields, TheSchemaIsAnObjectAtEveryLevelWithATypeForEveryField) {
  Sample s;
  JsonFields w(JsonFields::Mode::kSchema);
  visit(s, w);
  const auto j = nlohmann::json::parse(w.finish());
  EXPECT_EQ(j["type"], "object");
  const auto& p = j["properties"];
  EXPECT_EQ(p["x"]["type"], "number");
  EXPECT_EQ(p["x"]["description"], "an angle [rad]");
  EXPECT_EQ(p["not_finite"]["type"], "number");
  EXPECT_EQ(p["t"]["type"], "integer");
  EXPECT_EQ(p["flag"]["type"], "boolean");
  EXPECT_EQ(p["inner"]["type"], "object");
  EXPECT_EQ(p["inner"]["properties"]["raw"]["type"], "array");
  EXPECT_EQ(p["inner"]["properties"]["raw"]["items"]["type"], "integer");
  EXPECT_EQ(j.dump().find("null"), std::string::npos);
}

TEST(JsonFields, BytesAreBase64WithTheirEncodingInTheSchema) {
  const std::uint8_t bytes[] = {'M', 'a', 'n', 'y', 0xff};
  JsonFields m(JsonFields::Mode::kMessage);
  m.base64("data", bytes, "bytes");
  EXPECT_EQ(m.finish(), R"({"data":"TWFuef8="})");  // RFC 4648: "Many" + 0xff, one pad
  JsonFields s(JsonFields::Mode::kSchema);
  s.base64("data", bytes, "bytes");
  const auto j = nlohmann::json::parse(s.finish());
  EXPECT_EQ(j["properties"]["data"]["type"], "string");
  EXPECT_EQ(j["properties"]["data"]["contentEncoding"], "base64");
}

std::string temp_path(const char* name) {
  return ::testing::TempDir() + name;
}

void write_sample_file(const std::string& path, int messages) {
  std::remove(path.c_str());
  FileSink sink(path);
  McapOptions opt;
  opt.chunk_size = 4096;  // several chunks
  McapWriter w(sink, opt);
  const std::string schema = R"({"type":"object"})";
  const auto s = w.add_schema("s", "jsonschema", {reinterpret_cast<const std::uint8_t*>(schema.data()), schema.size()});
  const auto a = w.add_channel(s, "/a", "json");
  const auto b = w.add_channel(s, "/b", "json");
  for (int i = 0; i < messages; ++i) {
    const std::string m = "{\"i\":" + std::to_string(i) + "}";
    w.write_message(i % 3 ? a : b, static_cast<std::uint32_t>(i), static_cast<std::uint64_t>(i) * 1000, 0,
                    {reinterpret_cast<const std::uint8_t*>(m.data()), m.size()});
  }
  w.write_metadata("run", {{"key", "value"}});
  ASSERT_TRUE(w.close());
}

TEST(McapReader, ReadsWhatTheWriterWroteInOrderThroughZstdChunks) {
  const auto path = temp_path("reader.mcap");
  write_sample_file(path, 2000);
  std::vector<int> seen;
  std::size_t on_b = 0;
  const auto summary = read_mcap(path, [&](const McapMessageView& m) {
    seen.push_back(nlohmann::json::parse(m.data)["i"].get<int>());
    EXPECT_EQ(m.log_time_ns, static_cast<std::uint64_t>(seen.back()) * 1000);
    if (m.channel.topic == "/b") ++on_b;
  });
  ASSERT_EQ(seen.size(), 2000u);
  for (int i = 0; i < 2000; ++i) ASSERT_EQ(seen[static_cast<std::size_t>(i)], i);
  EXPECT_EQ(on_b, 667u);
  EXPECT_GT(summary.chunks, 3u);
  EXPECT_TRUE(summary.complete);
  EXPECT_EQ(metadata_value(summary, "run", "key"), "value");
}

TEST(McapReader, RefusesAChunkWhoseCrcIsWrongAndAFileCutOff) {
  const auto path = temp_path("damaged.mcap");
  write_sample_file(path, 500);
  std::ifstream in(path, std::ios::binary);
  std::string bytes{std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
  in.close();
  // The first chunk's uncompressed CRC (after magic 8, opcode 1, length 8, Header record,
  // then the chunk's opcode, length and three u64): flip one bit of it.
  const std::size_t header_len = static_cast<std::size_t>(static_cast<unsigned char>(bytes[9]));
  const std::size_t chunk = 8 + 9 + header_len;
  ASSERT_EQ(static_cast<unsigned char>(bytes[chunk]), 0x06);
  std::string bad = bytes;
  bad[chunk + 9 + 24] = static_cast<char>(bad[chunk + 9 + 24] ^ 1);
  const auto bad_path = temp_path("damaged_crc.mcap");
  std::ofstream(bad_path, std::ios::binary) << bad;
  EXPECT_THROW(read_mcap(bad_path, [](const McapMessageView&) {}), ConfigError);
  const auto cut_path = temp_path("cut.mcap");
  std::ofstream(cut_path, std::ios::binary) << bytes.substr(0, bytes.size() / 2);
  EXPECT_THROW(read_mcap(cut_path, [](const McapMessageView&) {}), ConfigError);
  std::size_t n = 0;
  const auto s = read_mcap(
      cut_path, [&](const McapMessageView&) { ++n; }, true);
  EXPECT_FALSE(s.complete);
  EXPECT_GT(n, 0u);
  EXPECT_LT(n, 500u);
}

}  // namespace
}  // namespace telemanip::recording
