# The device layer below both stations: the device interfaces and their types, byte streams
# (serial, TCP, pty), the wire protocols and the real drivers (SDH2, DSACON32m). No MuJoCo.
add_library(telemanip_devices
  src/io/byte_stream.cpp
  src/io/toml_reader.cpp
  src/dsa/dsa_protocol.cpp
  src/dsa/pad_layout.cpp
  src/dsa/device_clock.cpp
  src/dsa/dsa_reader.cpp
  src/sdh2/sdh2_protocol.cpp
  src/sdh2/sdh2_hand_config.cpp
  src/sdh2/sdh2_hand.cpp)
target_include_directories(telemanip_devices PUBLIC include)
target_compile_options(telemanip_devices PRIVATE ${TELEMANIP_FUZZ_COVERAGE})  # empty outside the fuzz tree
target_link_libraries(telemanip_devices PUBLIC telemanip_common PRIVATE util tomlplusplus::tomlplusplus Threads::Threads)
