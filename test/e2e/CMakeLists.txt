# Online learning end to end.
#  - learning_test: the whole simulated rig in one process (plant + emulated devices + RigCore in
#    lockstep + session + learner), many seeds, against the NLopt optimum of the noise-free plant.
#  - three_process_test.sh: heave-sim + heave-rig + heave learn over LCM udpm (ttl=0) inside a
#    private network namespace, with the cross-process fault cases.
if(TARGET heave_bench)
  heave_add_test(NAME e2e_learning_test SOURCES learning_test.cpp LIBS heave_bench heave_simrig
                 LABELS integration learning)
endif()

if(TARGET heave-sim AND TARGET heave-rig AND TARGET heave)
  # The third party of the scripts: plays the host for bad_policy, watches the rig, checks run dirs.
  add_executable(heave_e2e_probe e2e_probe.cpp e2e_probe_raw.cpp)
  target_link_libraries(heave_e2e_probe PRIVATE heave_common heave_lcmtypes heave_sim heave_session
                        tomlplusplus::tomlplusplus CLI11::CLI11 heave_warnings)
  # The link cases (interrupt, forged sender, full disk) are in three_process_link_cases.sh.
  foreach(case learn resume kill_sim bad_policy interrupt forged_unsigned forged_signed disk_full excite)
    add_test(NAME e2e_three_process_${case}
             COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/three_process_test.sh ${case}
                     $<TARGET_FILE:heave-sim> $<TARGET_FILE:heave-rig> $<TARGET_FILE:heave>
                     ${CMAKE_CURRENT_BINARY_DIR}/three_process_${case} $<TARGET_FILE:heave_e2e_probe>
                     ${CMAKE_CURRENT_SOURCE_DIR})
    set_tests_properties(e2e_three_process_${case} PROPERTIES LABELS "e2e" TIMEOUT 300
                         SKIP_RETURN_CODE 77)
  endforeach()
endif()
