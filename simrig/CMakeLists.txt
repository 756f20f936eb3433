# heave_simrig: the simulated rig in one process (docs/design.md §2.3): the plant and its emulated
# devices, RigCore and ControlLoop in lockstep over the in-process bus. The only library that links
# both the simulator and the firmware. SessionRig, which plugs it into a learning session, is built
# where the host is.
add_library(heave_simrig
  src/sim_rig.cpp
  src/closed_loop.cpp
)
target_include_directories(heave_simrig PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(heave_simrig PUBLIC heave_sim heave_rig_io heave_rig_core heave_common heave_lcmtypes
                      PRIVATE heave_warnings)
if(TARGET heave_session)
  target_sources(heave_simrig PRIVATE src/session_rig.cpp)
  target_link_libraries(heave_simrig PUBLIC heave_session)
endif()
