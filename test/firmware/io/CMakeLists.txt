# heave_rig_io's units: the LCM link, the replay guard, the link's wake-up and the control loop.
foreach(unit lcm_link replay_guard wakeup control_loop)
  heave_add_test(NAME ${unit}_test SOURCES ${unit}_test.cpp LIBS heave_rig_io LABELS unit)
  target_include_directories(${unit}_test PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/..)  # rig_harness.hpp
endforeach()
