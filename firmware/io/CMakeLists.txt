# heave_rig_io: the I/O around the core: the LCM link on its own thread, the replay guard's state
# file, the 1 kHz ControlLoop and the link's wake-up (docs/design.md §4).
add_library(heave_rig_io
  src/lcm_link.cpp
  src/replay_guard.cpp
  src/control_loop.cpp
  src/wakeup.cpp
)
target_include_directories(heave_rig_io PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(heave_rig_io PUBLIC heave_rig_core heave_common heave_auth heave_lcmtypes lcm::lcm Threads::Threads
                      PRIVATE heave_warnings)
