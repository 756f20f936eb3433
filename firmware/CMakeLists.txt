# heave-rig's I/O-free core (rig-core) and, below, its I/O and executable (rig-io).
add_library(heave_rig_core
  src/config.cpp
  src/faults.cpp
  src/drivers.cpp
  src/centering_controller.cpp
  src/policy_table.cpp
  src/control_law.cpp
  src/reward_calculator.cpp
  src/safety.cpp
  src/director.cpp
  src/rig_core.cpp
  src/rig_core_link.cpp
)
target_include_directories(heave_rig_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(heave_rig_core PUBLIC heave_common heave_lcmtypes tomlplusplus::tomlplusplus
                      PRIVATE heave_warnings)

# rig-io: the I/O around the core (LCM link on its own thread, the 1 kHz loop) and heave-rig.
add_library(heave_rig_io
  src/lcm_link.cpp
  src/replay_guard.cpp
  src/control_loop.cpp
  src/wakeup.cpp
)
target_include_directories(heave_rig_io PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(heave_rig_io PUBLIC heave_rig_core heave_common heave_auth heave_lcmtypes lcm::lcm Threads::Threads
                      PRIVATE heave_warnings)

add_executable(heave-rig app/main.cpp)
target_link_libraries(heave-rig PRIVATE heave_rig_io heave_version CLI11::CLI11 heave_warnings)
