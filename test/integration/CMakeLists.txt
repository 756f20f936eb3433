# The simulated rig (heave_simrig: firmware core + plant in one process, inproc:, lockstep) and heave-rig + heave-sim as processes.
set(HEAVE_RIG_CONFIG_FILE ${PROJECT_SOURCE_DIR}/firmware/config/rig.toml)
foreach(t rig_plant_test rig_plant_alloc_test)
  heave_add_test(NAME ${t} SOURCES ${t}.cpp LIBS heave_simrig LABELS integration)
  target_compile_definitions(${t} PRIVATE HEAVE_RIG_CONFIG_FILE="${HEAVE_RIG_CONFIG_FILE}")
endforeach()
target_link_libraries(rig_plant_alloc_test PRIVATE heave_allocation_counter)

# Multi-process: heave-rig + heave-sim over unix:@, LCM in the test's own network namespace.
heave_add_test(NAME rig_sim_e2e_test SOURCES rig_sim_e2e_test.cpp LIBS heave_common heave_lcmtypes LABELS e2e integration)
target_compile_definitions(rig_sim_e2e_test PRIVATE HEAVE_RIG_CONFIG_FILE="${HEAVE_RIG_CONFIG_FILE}"
                           HEAVE_RIG_EXE="$<TARGET_FILE:heave-rig>" HEAVE_SIM_EXE="$<TARGET_FILE:heave-sim>")
add_dependencies(rig_sim_e2e_test heave-rig heave-sim)

# heave simulate's closed loop (simrig/src/closed_loop.cpp) through the real binary.
if(TARGET heave)
  heave_add_test(NAME simulate_closed_loop_test SOURCES simulate_closed_loop_test.cpp LABELS integration)
  target_compile_definitions(simulate_closed_loop_test PRIVATE HEAVE_EXE="$<TARGET_FILE:heave>")
  add_dependencies(simulate_closed_loop_test heave)
endif()

heave_add_test(NAME heave_rig_cli_test SOURCES heave_rig_cli_test.cpp LABELS integration)
target_compile_definitions(heave_rig_cli_test PRIVATE HEAVE_RIG_EXE="$<TARGET_FILE:heave-rig>")
add_dependencies(heave_rig_cli_test heave-rig)
