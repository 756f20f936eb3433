# heave_simrig's units: the one-process rig and the closed-loop run (the long closed-loop suites
# are in test/integration).
heave_add_test(NAME sim_rig_test SOURCES sim_rig_test.cpp LIBS heave_simrig LABELS unit)
heave_add_test(NAME closed_loop_test SOURCES closed_loop_test.cpp LIBS heave_simrig LABELS unit)
if(TARGET heave_session)
  heave_add_test(NAME session_rig_test SOURCES session_rig_test.cpp LIBS heave_simrig LABELS unit)
endif()
