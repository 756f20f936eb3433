# heave_auth: HMAC-SHA256 tags on HEAVE_POLICY / HEAVE_COMMAND (docs/hardening.md), with libsodium
# from Debian (libsodium-dev; Debian ships no CMake config for it). Its own library so only the LCM
# link and the host's signer link libsodium.
find_path(SODIUM_INCLUDE_DIR sodium.h REQUIRED)
find_library(SODIUM_LIBRARY sodium REQUIRED)
add_library(heave_auth src/auth.cpp)
target_include_directories(heave_auth PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include PRIVATE ${SODIUM_INCLUDE_DIR})
target_link_libraries(heave_auth PUBLIC heave_common heave_lcmtypes PRIVATE ${SODIUM_LIBRARY} heave_warnings)
