add_subdirectory(hand)
add_subdirectory(haptic)

add_executable(telemanip_sim src/main.cpp)
target_link_libraries(telemanip_sim PRIVATE telemanip_sim_haptic telemanip_sim_hand telemanip_console telemanip_recording)

# The SDH2 + DSACON32m emulator: both wire protocols on ptys or TCP, backed by the MuJoCo hand.
add_executable(hand_emulator
  emulator/hand_emulator.cpp
  emulator/device_port.cpp
  emulator/sdh2_firmware.cpp
  emulator/dsa_firmware.cpp
  emulator/fault_plan.cpp)
target_link_libraries(hand_emulator PRIVATE telemanip_sim_hand telemanip_devices)
