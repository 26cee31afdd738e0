add_library(telemanip_remote
  src/finger_kinematics.cpp
  src/tactile_layout.cpp
  src/contact_estimator.cpp
  src/checker.cpp
  src/gamma_estimator.cpp
  src/remote_station.cpp
  src/remote_port.cpp
  src/remote_telemetry.cpp
  src/remote_assembly.cpp
  src/grasp_sequencer.cpp
  src/grasp_controller.cpp
  src/feedback_publisher.cpp
  src/telemetry_observer.cpp
  src/holding_statistics.cpp
  src/slip_truth.cpp
  src/slip_detector.cpp
  src/slip_statistics.cpp
  src/remote_options.cpp
  src/remote_console.cpp
  src/remote_events.cpp)
target_include_directories(telemanip_remote PUBLIC include)
# The texel geometry: the simulator's tactile synthesis calls it for every contact of every
# physics step (CMakeLists.txt, telemanip_optimise_hot_sources).
telemanip_optimise_hot_sources(src/tactile_layout.cpp)
# The station's code for any hand: no MuJoCo (the simulated hand is sim/hand).
target_link_libraries(telemanip_remote PUBLIC telemanip_protocol telemanip_devices Eigen3::Eigen PRIVATE nlohmann_json::nlohmann_json)

add_executable(remote_station src/main.cpp)
target_link_libraries(remote_station PRIVATE telemanip_remote telemanip_console telemanip_recording)
# --hand sim links the simulated hand (and MuJoCo); OFF builds a remote_station for real hands
# only, with no MuJoCo in it.
if(TELEMANIP_REMOTE_SIM_HAND)
  target_link_libraries(remote_station PRIVATE telemanip_sim_hand)
  target_compile_definitions(remote_station PRIVATE TELEMANIP_WITH_SIM_HAND=1)
endif()

# telemanip_replay: the Checker re-run offline on a recording (issue #28).
add_library(telemanip_replay_engine replay/replay.cpp replay/export_rows.cpp replay/console_replay.cpp)
target_include_directories(telemanip_replay_engine PUBLIC replay)
target_link_libraries(telemanip_replay_engine PUBLIC telemanip_remote telemanip_local telemanip_console telemanip_recording)
add_executable(telemanip_replay replay/main.cpp)
target_link_libraries(telemanip_replay PRIVATE telemanip_replay_engine)
