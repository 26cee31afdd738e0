add_library(telemanip_protocol
  src/codec.cpp
  src/scheme_ports.cpp
  src/messages.cpp
  src/authenticator.cpp
  src/session_cipher.cpp
  src/handshake.cpp
  src/secure_channel.cpp
  src/session_guard.cpp
  src/message_receiver.cpp
  src/delay_bound_guard.cpp
  src/channel_model.cpp
  src/delay_shim.cpp
  src/udp_transport.cpp
  src/security_options.cpp
  src/station_identity.cpp
  src/source_budgets.cpp
  src/cookie_jar.cpp)
target_include_directories(telemanip_protocol PUBLIC include)
target_compile_options(telemanip_protocol PRIVATE ${TELEMANIP_FUZZ_COVERAGE})  # empty outside the fuzz tree
target_link_libraries(telemanip_protocol PUBLIC telemanip_common PkgConfig::SODIUM Boost::headers)
