# heave_rig_core's units. rig_core_alloc_test is its own binary: heave_allocation_counter replaces
# the global operator new to count allocations.
foreach(unit config faults drivers control_law centering_controller policy_table reward_calculator safety director
        spsc_queue rig_core rig_core_alloc)
  heave_add_test(NAME ${unit}_test SOURCES ${unit}_test.cpp LIBS heave_rig_core LABELS unit)
  target_include_directories(${unit}_test PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/..)  # rig_harness.hpp, rig_mock.hpp
endforeach()
target_link_libraries(rig_core_alloc_test PRIVATE heave_allocation_counter)
target_compile_definitions(config_test PRIVATE HEAVE_RIG_CONFIG_DIR="${PROJECT_SOURCE_DIR}/firmware/config")
