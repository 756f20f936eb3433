# heave monitor's page in headless Chromium (docs/monitor.md §6): live over LCM in a network
# namespace with heave-sim, heave-rig and heave learn, and replayed from a run directory.
if(TARGET heave-sim AND TARGET heave-rig AND TARGET heave)
  foreach(case live replay)
    add_test(NAME browser.monitor_${case}
             COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/monitor_browser_test.sh ${case}
                     $<TARGET_FILE:heave-sim> $<TARGET_FILE:heave-rig> $<TARGET_FILE:heave>
                     ${CMAKE_CURRENT_BINARY_DIR}/monitor_${case} ${CMAKE_CURRENT_SOURCE_DIR})
    set_tests_properties(browser.monitor_${case} PROPERTIES LABELS "browser" TIMEOUT 240 SKIP_RETURN_CODE 77)
  endforeach()
endif()

# heave monitor's usage errors: exit 2, naming what was wrong and what would do.
if(TARGET heave)
  add_test(NAME cli.monitor_needs_one_source COMMAND sh -c
    "$<TARGET_FILE:heave> monitor 2>&1; echo exit=$?; $<TARGET_FILE:heave> monitor --lcm-url udpm://239.255.76.67:7667 --run /tmp 2>&1; echo exit=$?")
  set_tests_properties(cli.monitor_needs_one_source PROPERTIES LABELS "cli;monitor"
    PASS_REGULAR_EXPRESSION "give --lcm-url URL to watch a run live, or --run RUN_DIR to replay one[^\n]*\nexit=2\n.*replay one[^\n]*\nexit=2")
  add_test(NAME cli.monitor_refuses_remote_without_the_flag COMMAND sh -c
    "$<TARGET_FILE:heave> monitor --run /tmp --listen 0.0.0.0:0 2>&1; echo exit=$?")
  set_tests_properties(cli.monitor_refuses_remote_without_the_flag PROPERTIES LABELS "cli;monitor"
    PASS_REGULAR_EXPRESSION "not a loopback address: the page has no authentication; add --allow-remote[^\n]*\nexit=2")
  add_test(NAME cli.monitor_names_a_bad_run_directory COMMAND sh -c
    "$<TARGET_FILE:heave> monitor --run /nonexistent/run 2>&1; echo exit=$?")
  set_tests_properties(cli.monitor_names_a_bad_run_directory PROPERTIES LABELS "cli;monitor"
    PASS_REGULAR_EXPRESSION "/nonexistent/run: not a run directory \\(no config.toml[^\n]*\nexit=2")
endif()
