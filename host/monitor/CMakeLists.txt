# heave_monitor: heave monitor's server, its feeds and the page's state (docs/monitor.md). The page
# (www/) is built into the library as C++ raw strings (src/assets.hpp).
# Debian's cpp-httplib is a compiled library: its pkg-config file carries the defines (TLS, zlib,
# brotli) its header must be read with to match it.
find_package(PkgConfig QUIET)
if(PkgConfig_FOUND)
  pkg_check_modules(HTTPLIB QUIET IMPORTED_TARGET GLOBAL cpp-httplib)
endif()
find_package(nlohmann_json 3 QUIET GLOBAL)
if(NOT HTTPLIB_FOUND OR NOT nlohmann_json_FOUND)
  message(FATAL_ERROR "heave monitor needs Debian's libcpp-httplib-dev and nlohmann-json3-dev: run scripts/setup.sh")
endif()

set(HEAVE_MONITOR_WWW index.html monitor.js monitor.css)
set(www_sources)
foreach(f ${HEAVE_MONITOR_WWW})
  list(APPEND www_sources ${CMAKE_CURRENT_SOURCE_DIR}/www/${f})
endforeach()
set(assets_cpp ${CMAKE_CURRENT_BINARY_DIR}/www_assets.cpp)
add_custom_command(OUTPUT ${assets_cpp}
  COMMAND ${CMAKE_COMMAND} -DOUT=${assets_cpp} -DDIR=${CMAKE_CURRENT_SOURCE_DIR}/www
          "-DFILES=${HEAVE_MONITOR_WWW}" -P ${CMAKE_CURRENT_SOURCE_DIR}/cmake/embed_www.cmake
  DEPENDS ${www_sources} ${CMAKE_CURRENT_SOURCE_DIR}/cmake/embed_www.cmake
  COMMENT "embedding heave monitor's page"
  VERBATIM)

add_library(heave_monitor
  src/monitor_state.cpp
  src/update_hub.cpp
  src/feeds.cpp
  src/monitor.cpp
  ${assets_cpp}
)
target_include_directories(heave_monitor PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
                           PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(heave_monitor PUBLIC heave_session heave_common heave_lcmtypes lcm::lcm
                      PRIVATE PkgConfig::HTTPLIB nlohmann_json::nlohmann_json Threads::Threads heave_warnings)
