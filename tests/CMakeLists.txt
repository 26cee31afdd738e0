find_package(GTest REQUIRED)
include(GoogleTest)

add_executable(protocol_tests
  protocol/codec_test.cpp
  protocol/auth_test.cpp
  protocol/channel_model_test.cpp
  protocol/delay_shim_test.cpp
  protocol/link_test.cpp
  common/common_test.cpp)
target_link_libraries(protocol_tests PRIVATE telemanip_protocol GTest::gtest_main)
gtest_discover_tests(protocol_tests DISCOVERY_TIMEOUT 30)

if(TELEMANIP_FUZZ)
  add_executable(fuzz_verify_decode fuzz/fuzz_verify_decode.cpp)
  target_compile_options(fuzz_verify_decode PRIVATE -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=all)
  target_link_options(fuzz_verify_decode PRIVATE -fsanitize=fuzzer,address,undefined)
  target_link_libraries(fuzz_verify_decode PRIVATE telemanip_protocol)
endif()

add_executable(local_tests
  local/local_controller_test.cpp
  local/local_closed_loop_test.cpp
  local/operator_profile_test.cpp)
target_link_libraries(local_tests PRIVATE telemanip_local GTest::gtest_main)
gtest_discover_tests(local_tests DISCOVERY_TIMEOUT 30)

add_executable(remote_debug remote/debug_main.cpp)
target_link_libraries(remote_debug PRIVATE telemanip_remote)
add_executable(remote_trace remote/debug_trace.cpp)
target_link_libraries(remote_trace PRIVATE telemanip_remote)

add_executable(remote_tests
  remote/kinematics_tactile_test.cpp
  remote/checker_test.cpp
  remote/object_spec_test.cpp
  remote/remote_closed_loop_test.cpp)
target_link_libraries(remote_tests PRIVATE telemanip_remote GTest::gtest_main)
gtest_discover_tests(remote_tests DISCOVERY_TIMEOUT 30)
