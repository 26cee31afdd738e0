# Userspace delay relay: the shim's channel models between two UDP endpoints, for hosts
# without netem (containers, these VMs). The tc/ip scripts beside it need no build.
add_executable(delay_relay src/delay_relay.cpp)
target_link_libraries(delay_relay PRIVATE telemanip_protocol)
