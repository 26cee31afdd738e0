// Writes a sample recording for the reference reader's check (check_reference_reader.py):
// three JSON channels with jsonschema schemas, N messages each at 1 kHz, 200 Hz and 30 Hz of a
// virtual second, zstd chunks, a metadata record. Usage: mcap_sample FILE [N_SECONDS]
#include <cstdio>
#include <cstdlib>
#include <string>

#include "telemanip/recording/mcap_writer.hpp"

using namespace telemanip::recording;

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: mcap_sample FILE [SECONDS]\n");
    return 2;
  }
  const int seconds = argc > 2 ? std::atoi(argv[2]) : 10;
  FileSink sink(argv[1]);
  McapOptions o;
  o.chunk_size = 64 * 1024;
  McapWriter w(sink, o);
  const std::string schema = R"({"type":"object","properties":{"t_s":{"type":"number"},"value":{"type":"number"}}})";
  const auto s = w.add_schema("telemanip.Sample", "jsonschema",
                              {reinterpret_cast<const std::uint8_t*>(schema.data()), schema.size()});
  const int rates[] = {1000, 200, 30};
  const std::uint16_t channels[] = {w.add_channel(s, "/device", "json"), w.add_channel(s, "/checker", "json"),
                                    w.add_channel(s, "/tactile", "json")};
  w.write_metadata("run", {{"object", "box40"}, {"commit", "test"}});
  std::uint32_t seq[3] = {0, 0, 0};
  for (std::uint64_t us = 0; us < static_cast<std::uint64_t>(seconds) * 1'000'000; us += 1000) {
    for (int c = 0; c < 3; ++c) {
      const std::uint64_t period_us = 1'000'000 / static_cast<std::uint64_t>(rates[c]);
      if (us % period_us >= 1000) continue;
      const std::string m = "{\"t_s\":" + std::to_string(static_cast<double>(us) * 1e-6) +
                            ",\"value\":" + std::to_string(seq[c] * 0.001) + "}";
      w.write_message(channels[c], seq[c]++, us * 1000, us * 1000,
                      {reinterpret_cast<const std::uint8_t*>(m.data()), m.size()});
    }
  }
  if (!w.close()) return 3;
  std::printf(
      "{\"messages\": %llu, \"chunks\": %u, \"bytes\": %llu, \"uncompressed_chunk_bytes\": %llu, "
      "\"compressed_chunk_bytes\": %llu, \"per_topic\": {\"/device\": %u, \"/checker\": %u, \"/tactile\": %u}}\n",
      static_cast<unsigned long long>(w.counts().messages), w.counts().chunks,
      static_cast<unsigned long long>(w.counts().bytes_written),
      static_cast<unsigned long long>(w.counts().uncompressed_chunk_bytes),
      static_cast<unsigned long long>(w.counts().compressed_chunk_bytes), seq[0], seq[1], seq[2]);
  return 0;
}
