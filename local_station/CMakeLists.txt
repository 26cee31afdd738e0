add_library(telemanip_local
  src/haptic_device.cpp
  src/teleoperation_controller.cpp
  src/pd_controller.cpp
  src/pd_damping_controller.cpp
  src/model_mediated_controller.cpp
  src/wave_controller.cpp
  src/tdpa_controller.cpp
  src/wall_spring.cpp
  src/device_clocked_run.cpp
  src/fault_latch.cpp
  src/rearm_request.cpp
  src/torque_safety.cpp
  src/local_station.cpp
  src/local_telemetry.cpp
  src/local_assembly.cpp
  src/stability_detector.cpp
  src/interaction_metrics.cpp
  src/local_options.cpp
  src/local_console.cpp
  src/local_events.cpp)
target_include_directories(telemanip_local PUBLIC include)
target_link_libraries(telemanip_local PUBLIC telemanip_protocol PRIVATE nlohmann_json::nlohmann_json)

# The program, with --device phantom where the OpenHaptics SDK was found (devices/phantom);
# the same main against the HD API double is tests' local_station_hd_double.
add_executable(local_station src/main.cpp)
target_link_libraries(local_station PRIVATE telemanip_sim_haptic telemanip_console telemanip_recording)
if(TELEMANIP_PHANTOM_SDK_FOUND)
  target_link_libraries(local_station PRIVATE telemanip_phantom)
  target_compile_definitions(local_station PRIVATE TELEMANIP_WITH_PHANTOM=1)
endif()
