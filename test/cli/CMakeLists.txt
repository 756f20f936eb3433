# The heave CLI as a user meets it: help, the waveform command, and clear errors with exit codes.
if(NOT TARGET heave)
  return()
endif()
function(heave_cli_test name)
  cmake_parse_arguments(ARG "WILL_FAIL" "PASS" "ARGS" ${ARGN})
  add_test(NAME cli.${name} COMMAND $<TARGET_FILE:heave> ${ARG_ARGS})
  set_tests_properties(cli.${name} PROPERTIES LABELS cli PASS_REGULAR_EXPRESSION "${ARG_PASS}")
endfunction()
heave_cli_test(help ARGS --help PASS "waveform")
heave_cli_test(waveform_sine ARGS waveform --preset sine --period 1 --amplitude 0.03 PASS "valid +yes")
heave_cli_test(waveform_json ARGS waveform --params 0.2,0.5,1,0.5,0.2 --json PASS "\"valid\": true")
heave_cli_test(waveform_too_fast ARGS waveform --preset square --period 0.3 --amplitude 0.05
               PASS "speed_mps: peak \\|z-dot\\| = [0-9.]+ m/s exceeds")
heave_cli_test(waveform_bad_number ARGS waveform --params 0.2,abc,1,0.5,0.2 PASS "'abc' is not a finite number")
heave_cli_test(waveform_wrong_count ARGS waveform --params 1,2,3 PASS "expected exactly 5")
heave_cli_test(waveform_bad_preset ARGS waveform --preset sawtooth PASS "unknown preset 'sawtooth'")
# Exit codes: 0 valid, 3 invalid policy, 2 usage error.
add_test(NAME cli.waveform_exit_codes COMMAND sh -c
  "$<TARGET_FILE:heave> waveform --preset sine >/dev/null && \
   { $<TARGET_FILE:heave> waveform --preset square --period 0.3 --amplitude 0.05 >/dev/null; [ $? -eq 3 ]; } && \
   { $<TARGET_FILE:heave> waveform --preset nope 2>/dev/null; [ $? -eq 2 ]; }")
set_tests_properties(cli.waveform_exit_codes PROPERTIES LABELS cli)
# heave demo with the antithetic baseline runs to its budget; a misspelt baseline is a usage error.
set(demo_dir ${CMAKE_CURRENT_BINARY_DIR}/demo_antithetic)
add_test(NAME cli.demo_antithetic COMMAND sh -c "rm -rf '${demo_dir}' && $<TARGET_FILE:heave> demo --baseline antithetic \
  --sigma 0.1 --flaps 60 --no-plot --json --out '${demo_dir}' 2>/dev/null")
set_tests_properties(cli.demo_antithetic PROPERTIES LABELS cli
  PASS_REGULAR_EXPRESSION "\"baseline\": \"antithetic\", \"sigma\": 0.1, .*\"trials\": 60, \"ok\": true")
add_test(NAME cli.demo_bad_baseline COMMAND sh -c
  "$<TARGET_FILE:heave> demo --baseline paired --no-plot 2>&1 >/dev/null | grep -q \"online, episodic or antithetic\" && \
   { $<TARGET_FILE:heave> demo --baseline paired --no-plot 2>/dev/null; [ $? -eq 2 ]; }")
set_tests_properties(cli.demo_bad_baseline PROPERTIES LABELS cli)
# A flag CLI11 refuses (out of range, unknown, malformed) is a usage error: exit 2 with the flag
# named, like every other usage error; --help still succeeds.
set(usage_check "$<TARGET_FILE:heave> learn --flaps -3 2>&1 >/dev/null | grep -q -- '--flaps' && \
   { $<TARGET_FILE:heave> learn --flaps -3 2>/dev/null; [ $? -eq 2 ]; } && \
   { $<TARGET_FILE:heave> --no-such-flag 2>/dev/null; [ $? -eq 2 ]; } && \
   $<TARGET_FILE:heave> --help >/dev/null")
if(TARGET heave-rig)
  string(APPEND usage_check " && $<TARGET_FILE:heave-rig> --rt-priority 99 2>&1 >/dev/null | grep -q -- '--rt-priority' && \
   { $<TARGET_FILE:heave-rig> --rt-priority 99 2>/dev/null; [ $? -eq 2 ]; } && $<TARGET_FILE:heave-rig> --help >/dev/null")
endif()
if(TARGET heave-sim)
  string(APPEND usage_check " && { $<TARGET_FILE:heave-sim> --seed x 2>/dev/null; [ $? -eq 2 ]; } && \
   $<TARGET_FILE:heave-sim> --help >/dev/null")
endif()
add_test(NAME cli.usage_errors_exit_2 COMMAND sh -c "${usage_check}")
set_tests_properties(cli.usage_errors_exit_2 PROPERTIES LABELS cli)
# --plant FILE (docs/sim.md §5-§6): the shipped file is --wing's plant, a changed value changes the
# output, a bad file is exit 2 naming the key; simulate, demo, bench learn and heave-sim.
set(heave_sim_exe "")
if(TARGET heave-sim)
  set(heave_sim_exe $<TARGET_FILE:heave-sim>)
endif()
add_test(NAME cli.plant_flag
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/plant_flag_test.sh $<TARGET_FILE:heave> "${heave_sim_exe}"
                 ${PROJECT_SOURCE_DIR}/sim/plants ${CMAKE_CURRENT_BINARY_DIR}/plant_flag)
set_tests_properties(cli.plant_flag PROPERTIES LABELS cli TIMEOUT 120)
# One exit-code table for heave, heave-rig and heave-sim (README; heave/common/exit_code.hpp): a
# case per code, and each usage error a new user met names the flag or word that was wrong.
if(TARGET heave-sim AND TARGET heave-rig)
  add_test(NAME cli.exit_codes
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/exit_codes_test.sh $<TARGET_FILE:heave> $<TARGET_FILE:heave-sim>
                   $<TARGET_FILE:heave-rig> ${CMAKE_CURRENT_BINARY_DIR}/exit_codes)
  set_tests_properties(cli.exit_codes PROPERTIES LABELS cli TIMEOUT 120)
  # heave learn's run directory over LCM (docs/design.md §6.3), three processes in a private
  # network namespace: a start that failed leaves a directory that a new start or a resume takes
  # over; resuming a finished run says so and moves nothing; --resume --flaps N extends the budget.
  add_test(NAME cli.learn_resume
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/learn_resume_test.sh $<TARGET_FILE:heave> $<TARGET_FILE:heave-sim>
                   $<TARGET_FILE:heave-rig> ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/learn_resume)
  set_tests_properties(cli.learn_resume PROPERTIES LABELS "cli;e2e" TIMEOUT 240 SKIP_RETURN_CODE 77)
endif()
# scripts/cmaes_driver.py as docs/benchmarks.md runs it: pycma-like progress lines and a summary, and
# an evaluator path that does not exist named with where heave is built.
add_test(NAME cli.cmaes_driver_progress COMMAND sh -c
  "out=$(/usr/bin/python3 ${PROJECT_SOURCE_DIR}/scripts/cmaes_driver.py --seed 1 -- $<TARGET_FILE:heave> evaluate \
     --task bowl --budget 40) && echo \"$out\" | grep -q '^Iterat #Fevals' && echo \"$out\" | grep -Eq '^ +1 +[0-9]+ +0 ' && \
   echo \"$out\" | grep -q 'flap budget spent after 40 flaps' && echo \"$out\" | grep -q '^final mean' && \
   { /usr/bin/python3 ${PROJECT_SOURCE_DIR}/scripts/cmaes_driver.py -- build/host/heave evaluate 2>&1 | \
     grep -q \"cannot run the evaluator 'build/host/heave': no such program\"; }")
set_tests_properties(cli.cmaes_driver_progress PROPERTIES LABELS cli TIMEOUT 60)
