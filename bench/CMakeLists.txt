find_package(benchmark REQUIRED)
# The counting operator new/delete pair trips GCC's mismatched-new-delete heuristic.
add_executable(bench_components bench_components.cpp)
target_link_libraries(bench_components PRIVATE telemanip_local telemanip_sim_hand benchmark::benchmark)
target_compile_options(bench_components PRIVATE -Wno-mismatched-new-delete)
# Not a speed test: each benchmark runs briefly and must not report an error (a benchmark that
# checks its own work, such as BM_Handshake's confirmed sessions, broke unseen when wire v5 added
# per-source budgets, and only bench/run_bench.sh noticed).
add_test(NAME bench_components_smoke COMMAND bench_components --benchmark_min_time=0.01)
set_tests_properties(bench_components_smoke PROPERTIES FAIL_REGULAR_EXPRESSION "ERROR OCCURRED" TIMEOUT 120)

add_executable(bench_loop bench_loop.cpp)
target_link_libraries(bench_loop PRIVATE telemanip_sim_haptic)
add_executable(bench_udp_pingpong bench_udp_pingpong.cpp)
target_link_libraries(bench_udp_pingpong PRIVATE telemanip_common)
# One remote servo tick with the object held (the harness of the remote closed-loop tests).
add_executable(bench_remote_tick bench_remote_tick.cpp)
target_link_libraries(bench_remote_tick PRIVATE telemanip_sim_hand)
# The PHANTOM's servo callback clocking the station, on the HD API double: period, jitter, and
# the allocations on the servo thread (a counting operator new: must be 0).
add_executable(bench_phantom_servo bench_phantom_servo.cpp)
target_link_libraries(bench_phantom_servo PRIVATE telemanip_phantom_double telemanip_hd_double telemanip_recording)
target_compile_options(bench_phantom_servo PRIVATE -Wno-mismatched-new-delete)
add_executable(bench_recording bench_recording.cpp)
target_link_libraries(bench_recording PRIVATE telemanip_sim_hand telemanip_recording)
target_compile_options(bench_recording PRIVATE -Wno-mismatched-new-delete)
