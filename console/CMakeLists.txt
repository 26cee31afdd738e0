# The operator console: HTTP + WebSocket server (Boost.Beast) in its own thread, and the
# static pages it serves (console/web, installed to share/telemanip/console).
add_library(telemanip_console src/console_server.cpp src/console_options.cpp src/foxglove_server.cpp)
target_include_directories(telemanip_console PUBLIC include)
target_link_libraries(telemanip_console PUBLIC telemanip_common CLI11::CLI11 PRIVATE Boost::headers PkgConfig::SODIUM Threads::Threads nlohmann_json::nlohmann_json)
target_compile_definitions(telemanip_console PRIVATE TELEMANIP_CONSOLE_DIR="${CMAKE_CURRENT_SOURCE_DIR}/web")
