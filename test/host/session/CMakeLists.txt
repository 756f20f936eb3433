# heave_session's units: config, priming, run directory, the session (its checkpoint, its priming),
# the LCM port, plots and progress.
foreach(unit config priming run_directory session session_state session_prior session_long_run session_limits session_priming raw_log lcm_session link_watch plot progress)
  heave_add_test(NAME host_session_${unit}_test SOURCES ${unit}_test.cpp LIBS heave_session LABELS unit host session)
endforeach()
