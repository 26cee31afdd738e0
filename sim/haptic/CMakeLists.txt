# The simulated haptic device: the PHANTOM's base joint as a rotor, the simulated operator's
# profiles, and the local side's assembly around them.
add_library(telemanip_sim_haptic
  src/operator_profile.cpp
  src/simulated_haptic_device.cpp
  src/simulated_local.cpp)
target_include_directories(telemanip_sim_haptic PUBLIC include)
target_link_libraries(telemanip_sim_haptic PUBLIC telemanip_local)
