# Firmware unit tests. rig-core's units first; rig-io appends its own lines below.
foreach(unit config drivers control_law centering_controller policy_table reward_calculator safety director
        spsc_queue rig_core rig_core_alloc)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${unit}_test.cpp)
    # rig_core_alloc_test is its own binary: it replaces the global operator new to count allocations.
    heave_add_test(NAME ${unit}_test SOURCES ${unit}_test.cpp LIBS heave_rig_core LABELS unit)
  endif()
endforeach()
if(TARGET config_test)
  target_compile_definitions(config_test PRIVATE HEAVE_RIG_CONFIG_DIR="${PROJECT_SOURCE_DIR}/firmware/config")
endif()
# rig-io: bus backends, LCM link, control loop.
heave_add_test(NAME can_bus_test SOURCES can_bus_test.cpp LIBS heave_common LABELS unit)
heave_add_test(NAME socketcan_bus_test SOURCES socketcan_bus_test.cpp LIBS heave_common LABELS unit)
target_include_directories(socketcan_bus_test PRIVATE ${PROJECT_SOURCE_DIR}/common/src)  # can_bus_internal.hpp
heave_add_test(NAME lcm_link_test SOURCES lcm_link_test.cpp LIBS heave_rig_io LABELS unit)
heave_add_test(NAME replay_guard_test SOURCES replay_guard_test.cpp LIBS heave_rig_io LABELS unit)
heave_add_test(NAME wakeup_test SOURCES wakeup_test.cpp LIBS heave_rig_io LABELS unit)
heave_add_test(NAME control_loop_test SOURCES control_loop_test.cpp LIBS heave_rig_io LABELS unit)
