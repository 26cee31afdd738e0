# The PHANTOM's OpenHaptics adapter. Built against the HD API double always (tests/doubles/
# hd_api: the adapter and DeviceClockedRun are tested on every commit), and against the real
# SDK when TELEMANIP_PHANTOM finds it (HD/hd.h and libHD; AUTO by default, ON requires it).
set(TELEMANIP_PHANTOM AUTO CACHE STRING "Build the OpenHaptics PHANTOM adapter against the SDK: AUTO, ON or OFF")
set_property(CACHE TELEMANIP_PHANTOM PROPERTY STRINGS AUTO ON OFF)

add_library(telemanip_phantom_config src/phantom_config.cpp)
target_include_directories(telemanip_phantom_config PUBLIC include)
target_link_libraries(telemanip_phantom_config PUBLIC telemanip_local telemanip_devices PRIVATE tomlplusplus::tomlplusplus)

# One adapter per HD backend: the same sources, another <HD/hd.h> and libHD.
function(telemanip_phantom_adapter target hd_target)
  add_library(${target} src/phantom_device.cpp)
  target_link_libraries(${target} PUBLIC telemanip_phantom_config PRIVATE ${hd_target})
endfunction()

telemanip_phantom_adapter(telemanip_phantom_double telemanip_hd_double)

set(TELEMANIP_PHANTOM_SDK_FOUND OFF PARENT_SCOPE)
if(NOT TELEMANIP_PHANTOM STREQUAL "OFF")
  find_path(OPENHAPTICS_INCLUDE_DIR HD/hd.h PATHS /usr/include /usr/local/include /opt/OpenHaptics/Developer/3.4.0/include)
  find_library(OPENHAPTICS_HD_LIBRARY HD PATHS /usr/lib /usr/local/lib /opt/OpenHaptics/Developer/3.4.0/lib)
  if(OPENHAPTICS_INCLUDE_DIR AND OPENHAPTICS_HD_LIBRARY)
    add_library(openhaptics_hd INTERFACE)
    target_include_directories(openhaptics_hd INTERFACE ${OPENHAPTICS_INCLUDE_DIR})
    target_link_libraries(openhaptics_hd INTERFACE ${OPENHAPTICS_HD_LIBRARY})
    telemanip_phantom_adapter(telemanip_phantom openhaptics_hd)
    set(TELEMANIP_PHANTOM_SDK_FOUND ON PARENT_SCOPE)
    message(STATUS "OpenHaptics found: local_station --device phantom drives a real PHANTOM")
  elseif(TELEMANIP_PHANTOM STREQUAL "ON")
    message(FATAL_ERROR "TELEMANIP_PHANTOM=ON but OpenHaptics (HD/hd.h, libHD) was not found: README 'On a real PHANTOM'")
  else()
    message(STATUS "OpenHaptics not found: local_station --device phantom says how to get it")
  endif()
endif()
