cmake_minimum_required(VERSION 3.20)
project(telemanip VERSION 0.1.0 LANGUAGES CXX)

# Bilateral dexterous telemanipulation under time delay: two stations over UDP.
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE RelWithDebInfo)
endif()

option(TELEMANIP_WERROR "Treat warnings as errors (on in CI)" OFF)
option(TELEMANIP_FUZZ "Build libFuzzer targets (needs clang)" OFF)
option(TELEMANIP_SANITIZE "Build everything with AddressSanitizer + UBSan" OFF)
option(TELEMANIP_BENCH "Build Google Benchmark targets" ON)
option(TELEMANIP_REMOTE_SIM_HAND "remote_station offers --hand sim (links the MuJoCo hand)" ON)

add_compile_options(-Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wno-sign-conversion)
if(TELEMANIP_WERROR)
  add_compile_options(-Werror)
endif()
if(TELEMANIP_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()
if(TELEMANIP_FUZZ)
  # The fuzz targets live in the sanitizer tree (cmake --preset asan), beside the whole suite.
  if(NOT TELEMANIP_SANITIZE OR NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "TELEMANIP_FUZZ needs clang and TELEMANIP_SANITIZE=ON (cmake --preset asan)")
  endif()
  # libFuzzer's coverage guidance goes into the libraries the fuzz targets reach (common,
  # protocol, devices); anywhere else it only slows the sanitizer pass (the pad collider 2.5x).
  set(TELEMANIP_FUZZ_COVERAGE -fsanitize=fuzzer-no-link)
endif()

# Code that runs inside every physics step of the simulator (the pad collider, the tactile
# synthesis), and the dense reference the collider is tested against, is optimised in every
# build type. In the clang sanitizer tree it also gets a high inlining threshold: its small
# fixed-size Eigen products, instrumented, grow past clang's default and stay calls (34 % of a
# sanitized runner step was Eigen's evaluators, un-inlined). The sanitizers still check every
# line of it.
function(telemanip_optimise_hot_sources)
  set(options -O2)
  if(TELEMANIP_SANITIZE AND CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    list(APPEND options -mllvm -inline-threshold=5000)
  endif()
  set_source_files_properties(${ARGN} DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR} PROPERTIES COMPILE_OPTIONS "${options}")
endfunction()

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(Boost 1.74 REQUIRED)
find_package(fmt REQUIRED)
find_package(spdlog REQUIRED)
find_package(CLI11 REQUIRED)
find_package(tomlplusplus REQUIRED)
find_package(nlohmann_json 3 REQUIRED)  # the console's JSON frames
find_package(Threads REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(SODIUM REQUIRED IMPORTED_TARGET libsodium)
pkg_check_modules(ZSTD REQUIRED IMPORTED_TARGET libzstd)  # recordings: MCAP chunks
find_package(ZLIB REQUIRED)                             # recordings: CRC-32

# Debian's libmujoco-dev ships no pkg-config and a CMake config that needs extra packages:
# locate the header and library directly (PAPER-NOTES, "MuJoCo facts").
find_path(MUJOCO_INCLUDE_DIR mujoco/mujoco.h REQUIRED)
find_library(MUJOCO_LIBRARY mujoco REQUIRED)
add_library(mujoco_debian INTERFACE)
target_include_directories(mujoco_debian INTERFACE ${MUJOCO_INCLUDE_DIR})
target_link_libraries(mujoco_debian INTERFACE ${MUJOCO_LIBRARY})

add_subdirectory(common)
add_subdirectory(devices)
add_subdirectory(protocol)
add_subdirectory(recording)
add_subdirectory(console)
# The PHANTOM adapter before the program that may link it (TELEMANIP_PHANTOM_SDK_FOUND), and
# the HD API double it is always built and tested against.
add_subdirectory(devices/phantom)
add_subdirectory(tests/doubles/hd_api)
add_subdirectory(local_station)
add_subdirectory(remote_station)
add_subdirectory(sim)
add_subdirectory(netem_scripts)

enable_testing()
add_subdirectory(tests)
if(TELEMANIP_BENCH)
  add_subdirectory(bench)
endif()

# The sanitizer tree's cold code, which no test runs in a hot loop (the browser console and the
# unit-test programs themselves), is compiled at -O0, still instrumented: under ASan + UBSan the
# optimiser is most of a file's compile time (foxglove_server.cpp 50 s at -O1, 21 s at -O0). The
# rest keeps -O1: the stations, the Checker and the simulator at -O0 made the sanitized runner
# 23x -> 13x real time, and the replay tools at -O0 made the recording test 21 -> 28 s. (Hot
# source files keep their own -O2, above.)
if(TELEMANIP_SANITIZE)
  foreach(target telemanip_console protocol_tests recording_tests device_tests console_tests common_tests local_tests
                 phantom_tests remote_tests)
    target_compile_options(${target} PRIVATE -O0)
  endforeach()
endif()

# Install like a Debian user expects: programs in bin/, data in share/telemanip/ (the programs
# find their objects relative to their own location), and `cpack -G DEB` for a .deb whose
# dependencies dpkg-shlibdeps computes from the binaries.
include(GNUInstallDirs)
install(TARGETS local_station remote_station telemanip_sim telemanip_replay hand_emulator delay_relay RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY remote_station/objects/ DESTINATION ${CMAKE_INSTALL_DATADIR}/telemanip/objects FILES_MATCHING PATTERN "*.toml")
install(DIRECTORY remote_station/hands/ DESTINATION ${CMAKE_INSTALL_DATADIR}/telemanip/hands FILES_MATCHING PATTERN "*.toml")
install(PROGRAMS tools/plot_run.py tools/telemetry.py tools/sweep_engine.py tools/stability_map.py tools/reach_table.py tools/sweep.py tools/contact_audit.py tools/relay_figures.py
        tools/docs_meta.py tools/program_logs.py
        DESTINATION ${CMAKE_INSTALL_DATADIR}/telemanip/tools)
install(PROGRAMS netem_scripts/loopback netem_scripts/netns netem_scripts/vary
        DESTINATION ${CMAKE_INSTALL_DATADIR}/telemanip/netem_scripts)
install(FILES netem_scripts/lib.sh DESTINATION ${CMAKE_INSTALL_DATADIR}/telemanip/netem_scripts)
install(DIRECTORY console/web/ DESTINATION ${CMAKE_INSTALL_DATADIR}/telemanip/console)
install(FILES README.md docs/PROTOCOL.md DESTINATION ${CMAKE_INSTALL_DOCDIR})
install(FILES docs/layouts/telemanip.foxglove-layout.json DESTINATION ${CMAKE_INSTALL_DATADIR}/telemanip/layouts)
# The Python operator client (docs/PROTOCOL.md) and its examples: python3-nacl (Recommends).
install(DIRECTORY clients/python/telemanip_client DESTINATION ${CMAKE_INSTALL_DATADIR}/telemanip/clients/python
        FILES_MATCHING PATTERN "*.py")
install(PROGRAMS clients/python/examples/sine_operator.py clients/python/examples/joystick_operator.py
        DESTINATION ${CMAKE_INSTALL_DATADIR}/telemanip/clients/python/examples)

set(CPACK_GENERATOR DEB)
set(CPACK_PACKAGE_NAME telemanip)
set(CPACK_PACKAGE_CONTACT "telemanip maintainers")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY "Bilateral dexterous telemanipulation under time delay: local and remote stations over UDP")
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
set(CPACK_STRIP_FILES ON)  # the debug info stays in the build tree
set(CPACK_DEBIAN_PACKAGE_RECOMMENDS "python3-matplotlib, iproute2, python3-nacl")
set(CPACK_DEBIAN_PACKAGE_SUGGESTS "python3-evdev")
set(CPACK_DEBIAN_PACKAGE_SECTION science)
include(CPack)
