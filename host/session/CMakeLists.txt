# heave_session: a learning run against a rig (heave learn over LCM, or the simulated rig): config,
# run directory, checkpoint and resume, plots, progress.
add_library(heave_session
  src/config.cpp
  src/priming.cpp
  src/raw_log.cpp
  src/session.cpp
  src/session_learner.cpp
  src/session_state.cpp
  src/session_flow.cpp
  src/session_priming.cpp
  src/run_directory.cpp
  src/lcm_session.cpp
  src/link_watch.cpp
  src/plot.cpp
  src/progress.cpp
)
target_include_directories(heave_session PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(heave_session PUBLIC heave_learning heave_config heave_common heave_auth heave_lcmtypes lcm::lcm
                      PRIVATE heave_warnings)
