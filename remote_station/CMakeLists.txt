add_library(telemanip_remote
  src/finger_kinematics.cpp
  src/tactile_pad.cpp
  src/checker.cpp
  src/gamma_estimator.cpp
  src/object_spec.cpp
  src/mujoco_model_xml.cpp
  src/mujoco_hand.cpp
  src/remote_station.cpp
  src/remote_port.cpp
  src/remote_telemetry.cpp
  src/remote_assembly.cpp
  src/grasp_sequencer.cpp
  src/holding_statistics.cpp
  src/slip_truth.cpp
  src/slip_detector.cpp
  src/slip_statistics.cpp
  src/remote_options.cpp
  src/remote_console.cpp)
target_include_directories(telemanip_remote PUBLIC include)
target_link_libraries(telemanip_remote PUBLIC telemanip_protocol telemanip_devices Eigen3::Eigen PRIVATE mujoco_debian tomlplusplus::tomlplusplus nlohmann_json::nlohmann_json)
target_compile_definitions(telemanip_remote PRIVATE TELEMANIP_OBJECTS_DIR="${CMAKE_CURRENT_SOURCE_DIR}/objects")

add_executable(remote_station src/main.cpp)
target_link_libraries(remote_station PRIVATE telemanip_remote telemanip_console)
