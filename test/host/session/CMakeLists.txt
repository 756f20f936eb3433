# heave_session's units: config, run directory, the session and its checkpoint, the LCM port, plots
# and progress.
foreach(unit config run_directory session session_state lcm_session plot progress)
  heave_add_test(NAME host_session_${unit}_test SOURCES ${unit}_test.cpp LIBS heave_session LABELS unit host session)
endforeach()
