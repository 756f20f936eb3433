# heave_common's units.
heave_add_test(NAME waveform_test SOURCES waveform_test.cpp LIBS heave_common LABELS unit)
heave_add_test(NAME reward_integrator_test SOURCES reward_integrator_test.cpp LIBS heave_common LABELS unit)
heave_add_test(NAME can_frames_test SOURCES can_frames_test.cpp LIBS heave_common LABELS unit)
heave_add_test(NAME lcmtypes_test SOURCES lcmtypes_test.cpp LIBS heave_lcmtypes LABELS unit)
heave_add_test(NAME dbc_test SOURCES dbc_test.cpp LIBS heave_common heave_canopen heave_rig_core LABELS unit)
target_compile_definitions(dbc_test PRIVATE HEAVE_DBC_PATH="${PROJECT_SOURCE_DIR}/common/heave.dbc")
heave_add_test(NAME lcm_subscribe_test SOURCES lcm_subscribe_test.cpp LIBS heave_common heave_lcmtypes lcm::lcm LABELS unit)
heave_add_test(NAME messages_test SOURCES messages_test.cpp LIBS heave_common heave_lcmtypes LABELS unit)
# The bus backends: inproc:, unix:@ and (over a socketpair) the socketcan read and write paths.
heave_add_test(NAME can_bus_test SOURCES can_bus_test.cpp LIBS heave_common LABELS unit)
heave_add_test(NAME socketcan_bus_test SOURCES socketcan_bus_test.cpp LIBS heave_common LABELS unit)
target_include_directories(socketcan_bus_test PRIVATE ${PROJECT_SOURCE_DIR}/common/src)  # its own library's can_bus_internal.hpp
