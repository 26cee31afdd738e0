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

add_compile_options(-Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wno-sign-conversion)
if(TELEMANIP_WERROR)
  add_compile_options(-Werror)
endif()
if(TELEMANIP_FUZZ)
  # Everything in a fuzz tree is instrumented for libFuzzer and the sanitizers (only the fuzz
  # targets and the libraries they use are built there).
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer)
endif()
if(TELEMANIP_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(Boost 1.74 REQUIRED)
find_package(fmt REQUIRED)
find_package(spdlog REQUIRED)
find_package(CLI11 REQUIRED)
find_package(tomlplusplus REQUIRED)
find_package(Threads REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(SODIUM REQUIRED IMPORTED_TARGET libsodium)

# Debian's libmujoco-dev ships no pkg-config and a CMake config that needs extra packages:
# locate the header and library directly (PAPER-NOTES, "MuJoCo facts").
find_path(MUJOCO_INCLUDE_DIR mujoco/mujoco.h REQUIRED)
find_library(MUJOCO_LIBRARY mujoco REQUIRED)
add_library(mujoco_debian INTERFACE)
target_include_directories(mujoco_debian INTERFACE ${MUJOCO_INCLUDE_DIR})
target_link_libraries(mujoco_debian INTERFACE ${MUJOCO_LIBRARY})

add_subdirectory(common)
add_subdirectory(protocol)
add_subdirectory(local_station)
add_subdirectory(remote_station)
add_subdirectory(sim)
add_subdirectory(netem_scripts)

enable_testing()
add_subdirectory(tests)
if(TELEMANIP_BENCH)
  add_subdirectory(bench)
endif()
