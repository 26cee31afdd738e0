find_package(GTest REQUIRED)
include(GoogleTest)

add_executable(protocol_tests
  protocol/codec_test.cpp
  protocol/auth_test.cpp
  protocol/handshake_test.cpp
  protocol/handshake_v5_test.cpp
  protocol/wire_vectors_test.cpp
  protocol/channel_model_test.cpp
  protocol/delay_shim_test.cpp
  protocol/link_test.cpp
  protocol/delay_bound_guard_test.cpp
  protocol/scheme_ports_test.cpp)
target_link_libraries(protocol_tests PRIVATE telemanip_protocol GTest::gtest_main)

add_executable(recording_tests recording/mcap_writer_test.cpp recording/event_queue_test.cpp recording/recording_io_test.cpp)
target_link_libraries(recording_tests PRIVATE telemanip_recording ZLIB::ZLIB PkgConfig::ZSTD GTest::gtest_main)
gtest_discover_tests(recording_tests DISCOVERY_TIMEOUT 30)
add_executable(mcap_sample recording/mcap_sample.cpp)
target_link_libraries(mcap_sample PRIVATE telemanip_recording)
add_test(NAME mcap_reference_reader
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/recording/check_reference_reader.py $<TARGET_FILE:mcap_sample>)
set_tests_properties(mcap_reference_reader PROPERTIES SKIP_RETURN_CODE 77)

add_executable(device_tests
  devices/dsa_protocol_test.cpp
  devices/sdh2_protocol_test.cpp
  devices/byte_stream_test.cpp
  devices/device_clock_test.cpp
  devices/sdh2_config_test.cpp
  devices/emulator_firmware_test.cpp
  ${CMAKE_SOURCE_DIR}/sim/emulator/sdh2_firmware.cpp
  ${CMAKE_SOURCE_DIR}/sim/emulator/dsa_firmware.cpp)
target_link_libraries(device_tests PRIVATE telemanip_devices GTest::gtest_main)
target_compile_definitions(device_tests PRIVATE SHIPPED_SDH2_CONFIG="${CMAKE_SOURCE_DIR}/remote_station/hands/sdh2.toml")
gtest_discover_tests(device_tests DISCOVERY_TIMEOUT 30)

add_executable(console_tests console/console_test.cpp)
target_link_libraries(console_tests PRIVATE telemanip_console telemanip_protocol GTest::gtest_main)
gtest_discover_tests(console_tests DISCOVERY_TIMEOUT 30)

add_executable(common_tests
  common/common_test.cpp
  common/telemetry_files_test.cpp
  common/telemetry_schema_test.cpp
  common/option_table_test.cpp)
target_link_libraries(common_tests PRIVATE telemanip_common GTest::gtest_main nlohmann_json::nlohmann_json)
gtest_discover_tests(common_tests DISCOVERY_TIMEOUT 30)
target_compile_definitions(protocol_tests PRIVATE WIRE_VECTORS_FILE="${CMAKE_CURRENT_SOURCE_DIR}/protocol/wire_v5_vectors.txt")
gtest_discover_tests(protocol_tests DISCOVERY_TIMEOUT 30)

if(TELEMANIP_FUZZ)
  # The libraries under test (common, protocol, devices) are built with -fsanitize=fuzzer-no-link
  # in this tree (TELEMANIP_FUZZ_COVERAGE), so libFuzzer's coverage guidance and the sanitizers
  # reach the codec, the MAC, the session guard and the device parsers, not only the harness.
  foreach(target fuzz_verify_decode fuzz_session_sequence fuzz_handshake)
    add_executable(${target} fuzz/${target}.cpp)
    target_compile_options(${target} PRIVATE -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=all)
    target_link_options(${target} PRIVATE -fsanitize=fuzzer,address,undefined)
    target_link_libraries(${target} PRIVATE telemanip_protocol)
  endforeach()
  # The device parsers: DSACON32m packets and frames, SDH2 reply lines (and the emulator's
  # firmware on the same bytes).
  add_executable(fuzz_dsa_frames fuzz/fuzz_dsa_frames.cpp)
  add_executable(fuzz_sdh2_replies fuzz/fuzz_sdh2_replies.cpp ${CMAKE_SOURCE_DIR}/sim/emulator/sdh2_firmware.cpp)
  foreach(target fuzz_dsa_frames fuzz_sdh2_replies)
    target_compile_options(${target} PRIVATE -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=all)
    target_link_options(${target} PRIVATE -fsanitize=fuzzer,address,undefined)
    target_link_libraries(${target} PRIVATE telemanip_devices)
  endforeach()
  # Each target's smoke run is a test of this tree (the sanitizer pass of scripts/test.sh), run
  # by ctest beside the others.
  set(TELEMANIP_FUZZ_SECONDS 20 CACHE STRING "Seconds of each libFuzzer smoke run (ctest fuzz_smoke_*)")
  foreach(name verify_decode session_sequence handshake dsa_frames sdh2_replies)
    add_test(NAME fuzz_smoke_${name}
             COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/smoke_run.sh $<TARGET_FILE:fuzz_${name}>
                     ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/corpus_${name} ${TELEMANIP_FUZZ_SECONDS}
                     ${CMAKE_BINARY_DIR}/fuzz-findings/${name})
    set_tests_properties(fuzz_smoke_${name} PROPERTIES COST ${TELEMANIP_FUZZ_SECONDS} TIMEOUT 300)
  endforeach()
endif()

add_executable(local_tests
  local/pd_controller_test.cpp
  local/controllers_test.cpp
  local/local_closed_loop_test.cpp
  local/operator_profile_test.cpp
  local/wall_spring_test.cpp
  local/local_station_test.cpp
  local/stability_metrics_test.cpp)
target_link_libraries(local_tests PRIVATE telemanip_sim_haptic GTest::gtest_main)
gtest_discover_tests(local_tests DISCOVERY_TIMEOUT 30)

# The PHANTOM adapter, the device-clocked run and the station's fault latch and safety limits,
# against the HD API double (tests/doubles/hd_api), and the same local_station main built on it.
add_executable(phantom_tests
  local/fault_latch_test.cpp
  local/torque_safety_test.cpp
  devices/phantom_config_test.cpp
  devices/phantom_device_test.cpp)
target_link_libraries(phantom_tests PRIVATE telemanip_phantom_double telemanip_hd_double telemanip_sim_haptic
                                            GTest::gtest_main)
gtest_discover_tests(phantom_tests DISCOVERY_TIMEOUT 30)
add_executable(local_station_hd_double ${CMAKE_SOURCE_DIR}/local_station/src/main.cpp)
target_link_libraries(local_station_hd_double PRIVATE telemanip_sim_haptic telemanip_console telemanip_phantom_double
                      telemanip_recording)
target_compile_definitions(local_station_hd_double PRIVATE TELEMANIP_WITH_PHANTOM=1)

add_executable(remote_tests
  remote/kinematics_tactile_test.cpp
  remote/checker_test.cpp
  remote/checker_wall_test.cpp
  remote/object_spec_test.cpp
  remote/remote_closed_loop_test.cpp
  remote/feedback_mode_test.cpp
  remote/remote_station_fault_test.cpp
  remote/grasp_sequencer_test.cpp
  remote/remote_port_test.cpp
  remote/slip_detector_test.cpp
  remote/slip_truth_test.cpp
  remote/checker_slip_test.cpp
  remote/simulated_hand_test.cpp
  remote/pad_collider_test.cpp
  remote/line_load_test.cpp)
target_link_libraries(remote_tests PRIVATE telemanip_sim_hand mujoco_debian GTest::gtest_main)
# pad_collider_test reaches into the simulated hand's internals (the collider, the model text).
target_include_directories(remote_tests PRIVATE ${PROJECT_SOURCE_DIR}/sim/hand/src)
# Its exact comparison samples the solids densely with small Eigen products: 8 min under the
# sanitizers at -O1 (CMakeLists.txt, telemanip_optimise_hot_sources).
telemanip_optimise_hot_sources(remote/pad_collider_test.cpp)
gtest_discover_tests(remote_tests DISCOVERY_TIMEOUT 30)

# The wire format's test vectors recomputed by an independent implementation (Python).
add_test(NAME wire_vectors_independent
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/protocol/check_wire_vectors.py)
set_tests_properties(wire_vectors_independent PROPERTIES SKIP_RETURN_CODE 77)

# docs/PROTOCOL.md against the code (sizes, vectors), and the Python client against the vectors.
add_test(NAME protocol_spec COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/protocol/check_protocol_spec.py)
add_test(NAME python_client_states COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/protocol/check_python_client_states.py)
set_tests_properties(protocol_spec python_client_states PROPERTIES SKIP_RETURN_CODE 77)

# The README's generated blocks match the files they come from (tools/refresh_docs.py).
add_test(NAME docs_in_sync COMMAND /usr/bin/python3 ${CMAKE_SOURCE_DIR}/tools/refresh_docs.py --check)
# The built programs' option tables against docs/figures/options.json (which the README renders).
add_test(NAME options_in_sync COMMAND /usr/bin/python3 ${CMAKE_SOURCE_DIR}/tools/option_tables.py
         --build ${CMAKE_BINARY_DIR} --check ${CMAKE_SOURCE_DIR}/docs/figures/options.json)
# Every C++ file as .clang-format says (skipped, exit 77, where clang-format is missing; not in CI).
add_test(NAME format_check COMMAND /usr/bin/python3 ${CMAKE_SOURCE_DIR}/tools/check_format.py)
set_tests_properties(format_check PROPERTIES SKIP_RETURN_CODE 77)

# Integration: the real binaries over localhost, and the virtual-time runner (Python stdlib only).
# ARGN: unittest's test names (one class of the file), where a file is split in two tests.
function(add_integration_test name file)
  add_test(NAME integration_${name} COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/integration/test_${file}.py ${ARGN})
  set_tests_properties(integration_${name} PROPERTIES ENVIRONMENT "TELEMANIP_BUILD=${CMAKE_BINARY_DIR}"
                       TIMEOUT 600 SKIP_RETURN_CODE 77)
endfunction()
foreach(suite stations runner controllers python_client contact_truth relay netem_scripts netns bad_config session_attacks
      faults package console sweep_engine real_hand phantom recording foxglove)
  add_integration_test(${suite} ${suite})
endforeach()
add_integration_test(attacks attacks Attacks)
add_integration_test(attacks_floods attacks Floods)
# 320 runs of the paper scenario (4 schemes x 8 objects x 10 channel seeds), two at a time.
# Label `background`: it only computes (virtual time, no wall-clock bound), so scripts/test.sh
# runs the main tree's in the idle scheduling class beside the sanitizer suite.
set_tests_properties(integration_controllers PROPERTIES TIMEOUT 1800 LABELS background)
# The floods take both cores, and the relay test bounds its largest delay within 5 ms: nothing
# else runs beside them but the idle-class `background` test, which any of their threads preempts. The real-time tests (PHANTOM double, real hand) run beside other tests:
# their 1 kHz loops preempt (SCHED_FIFO servo, 100 us fair slice), measured beside a full build.
# (label `quiet`: scripts/test.sh runs them after everything else, when the machine is idle).
set_tests_properties(integration_attacks_floods integration_relay PROPERTIES RUN_SERIAL TRUE LABELS quiet)
# The longest first (seconds, measured on the 2-core VM; ctest starts the highest COST first and
# a clean clone has no cost data of its own), so that no long test starts last.
foreach(cost_and_test 360:controllers 90:session_attacks 85:attacks 70:real_hand 65:phantom 65:stations 65:runner
        60:faults 45:contact_truth 40:python_client 30:console 25:netns 15:recording 15:sweep_engine)
  string(REPLACE ":" ";" pair ${cost_and_test})
  list(GET pair 0 cost)
  list(GET pair 1 suite)
  set_tests_properties(integration_${suite} PROPERTIES COST ${cost})
endforeach()
# Each starts all its runs at once, every run with its own 1 kHz SCHED_FIFO threads (the real
# hand's remotes and emulators, the PHANTOM double's servo threads and the stations): not the two
# files at once, so that no more than one file's FIFO threads share the two cores. (A CI-like run
# once saw three PHANTOM runs' servo callbacks all go silent for > 50 ms at one instant, with both
# files running; the lock did not stop it under another test schedule, and the cause is not found.
# The schedule of scripts/test.sh has not shown it.)
set_tests_properties(integration_real_hand integration_phantom PROPERTIES RESOURCE_LOCK fifo_runs_at_once)
# Both use the fixed namespace names tm_local/tm_remote.
set_tests_properties(integration_netem_scripts integration_netns PROPERTIES RESOURCE_LOCK netns)
