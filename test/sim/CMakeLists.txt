# heave_sim's units. The physics checks (docs/sim.md) carry the `physics` label.
heave_add_test(NAME plant_test SOURCES plant_test.cpp LIBS heave_sim heave_allocation_counter LABELS unit)
heave_add_test(NAME plant_drive_test SOURCES plant_drive_test.cpp LIBS heave_sim LABELS unit)
heave_add_test(NAME plant_physics_test SOURCES plant_physics_test.cpp LIBS heave_sim LABELS physics)
heave_add_test(NAME prescribed_run_test SOURCES prescribed_run_test.cpp LIBS heave_sim LABELS physics)
heave_add_test(NAME device_emulator_test SOURCES device_emulator_test.cpp LIBS heave_sim LABELS unit)
heave_add_test(NAME fault_spec_test SOURCES fault_spec_test.cpp LIBS heave_sim LABELS unit)
heave_add_test(NAME plant_file_test SOURCES plant_file_test.cpp LIBS heave_sim LABELS unit)
target_compile_definitions(plant_file_test PRIVATE HEAVE_PLANTS_DIR="${PROJECT_SOURCE_DIR}/sim/plants")
if(TARGET heave-sim)
  add_test(NAME heave_sim_cli_rejects_bad_wing COMMAND heave-sim --bus unix:@heave-sim-cli-test --wing flat)
  set_tests_properties(heave_sim_cli_rejects_bad_wing PROPERTIES WILL_FAIL TRUE LABELS "unit;sim")
  add_test(NAME heave_sim_cli_rejects_bad_fault
           COMMAND heave-sim --bus unix:@heave-sim-cli-fault-test --fault "drop=0.1,wobble=3" --duration 0.01)
  set_tests_properties(heave_sim_cli_rejects_bad_fault PROPERTIES
                       PASS_REGULAR_EXPRESSION "wobble.*accepted items: drop=FRACTION" LABELS "unit;sim")
  add_test(NAME heave_sim_cli_socketcan_error COMMAND heave-sim --bus socketcan:vcan-heave-none --duration 0.01)
  set_tests_properties(heave_sim_cli_socketcan_error PROPERTIES
                       FAIL_REGULAR_EXPRESSION "Segmentation|terminate called" PASS_REGULAR_EXPRESSION "socketcan"
                       LABELS "unit;sim")
endif()
if(TARGET heave AND TARGET heave_sim)
  add_test(NAME heave_simulate_prescribed_json
           COMMAND heave simulate --wing rigid --preset triangle --period 1 --amplitude 0.05 --flaps 3 --seed 4
                   --prescribed --json)
  set_tests_properties(heave_simulate_prescribed_json PROPERTIES
                       PASS_REGULAR_EXPRESSION "\"flap\": 3, \"reward\": [0-9.e+-]+, \"distance_m\"" LABELS "unit;sim;cli")
  add_test(NAME heave_simulate_rejects_unknown_wing
           COMMAND heave simulate --wing flat --preset sine --prescribed)
  set_tests_properties(heave_simulate_rejects_unknown_wing PROPERTIES
                       PASS_REGULAR_EXPRESSION "--wing: unknown wing 'flat' \\(expected rigid, rubber or pitching\\)"
                       LABELS "unit;sim;cli")
endif()
