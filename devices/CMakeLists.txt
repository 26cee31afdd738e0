# The device layer below both stations: the device interfaces and their types, byte streams
# (serial, TCP, pty), and the real drivers (SDH2, DSACON32m). No MuJoCo here.
add_library(telemanip_devices INTERFACE)
target_include_directories(telemanip_devices INTERFACE include)
