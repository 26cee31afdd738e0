# The simulated hand: the MuJoCo SDH2 pinch with its objects and synthesised tactile pads, and
# the remote side's assembly around it. The only library that links MuJoCo.
add_library(telemanip_sim_hand
  src/object_spec.cpp
  src/mujoco_model_xml.cpp
  src/mujoco_hand.cpp
  src/pad_collider.cpp
  src/column_contact.cpp
  src/line_load.cpp
  src/object_queries.cpp
  src/tactile_synthesizer.cpp
  src/simulated_remote.cpp)
target_include_directories(telemanip_sim_hand PUBLIC include)
target_link_libraries(telemanip_sim_hand PUBLIC telemanip_remote PRIVATE mujoco_debian tomlplusplus::tomlplusplus)
target_compile_definitions(telemanip_sim_hand PRIVATE TELEMANIP_OBJECTS_DIR="${PROJECT_SOURCE_DIR}/remote_station/objects")
# The pad collider and the tactile synthesis run inside every physics step: optimised in every
# build type, so that the sanitizer pass steps the simulator about as fast as MuJoCo's own
# (optimised) MPR, which the collider replaces (unoptimised Eigen made its runner runs 10x
# slower; the sanitizers still apply).
telemanip_optimise_hot_sources(src/pad_collider.cpp src/column_contact.cpp src/object_queries.cpp
                                    src/line_load.cpp src/tactile_synthesizer.cpp)
