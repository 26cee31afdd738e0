# Run recordings: the MCAP writer (issue #28). zlib for CRC-32, zstd for the chunks.
add_library(telemanip_recording src/mcap_writer.cpp src/mcap_reader.cpp src/mcap_recording.cpp)
target_include_directories(telemanip_recording PUBLIC include)
target_link_libraries(telemanip_recording PUBLIC telemanip_common fmt::fmt nlohmann_json::nlohmann_json PRIVATE ZLIB::ZLIB PkgConfig::ZSTD)
