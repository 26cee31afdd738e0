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
  src/json_fields.cpp
  src/csv_recorder.cpp
  src/log_dir.cpp
  src/telemetry_schema.cpp
  src/option_table.cpp
  src/command_line.cpp
  src/station_run_options.cpp
  ${CMAKE_CURRENT_BINARY_DIR}/build_info.cpp)
target_include_directories(telemanip_common PUBLIC include)
# nlohmann: the schema file holds an array of column objects, which JsonObject cannot build.
target_compile_options(telemanip_common PRIVATE ${TELEMANIP_FUZZ_COVERAGE})  # empty outside the fuzz tree
target_link_libraries(telemanip_common PUBLIC spdlog::spdlog fmt::fmt CLI11::CLI11 Threads::Threads
                      PRIVATE nlohmann_json::nlohmann_json)

# The commit the binaries are built from (the telemetry schema names it): re-read at every
# build, the file rewritten only when the commit changed.
add_custom_target(telemanip_build_info
  COMMAND ${CMAKE_COMMAND} -DSRC=${PROJECT_SOURCE_DIR} -DOUT=${CMAKE_CURRENT_BINARY_DIR}/build_info.cpp
          -P ${PROJECT_SOURCE_DIR}/cmake/build_info.cmake
  BYPRODUCTS ${CMAKE_CURRENT_BINARY_DIR}/build_info.cpp
  COMMENT "build commit")
add_dependencies(telemanip_common telemanip_build_info)
