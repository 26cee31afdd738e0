add_library(telemanip_common
  src/clock.cpp
  src/data_dir.cpp
  src/config_error.cpp
  src/endpoint.cpp
  src/latency_histogram.cpp
  src/fixed_rate_loop.cpp
  src/readiness_waiter.cpp
  src/realtime.cpp
  src/stop_signal.cpp
  src/json_writer.cpp
  src/csv_recorder.cpp
  src/log_dir.cpp)
target_include_directories(telemanip_common PUBLIC include)
target_link_libraries(telemanip_common PUBLIC spdlog::spdlog fmt::fmt CLI11::CLI11 Threads::Threads)
