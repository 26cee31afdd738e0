# The HD API double: <HD/hd.h> (the documented subset, its constant values) and a library that
# implements it over the simulated PHANTOM joint, so the OpenHaptics adapter is built and
# tested on every commit (tests/doubles/hd_api/include/hd_double/hd_double.hpp).
add_library(telemanip_hd_double src/hd_double.cpp)
target_include_directories(telemanip_hd_double PUBLIC include)
target_link_libraries(telemanip_hd_double PUBLIC telemanip_sim_haptic PRIVATE Threads::Threads)
