# heave_rig_core: everything heave-rig decides, without I/O: config, drivers, centering, policy
# table, control law, reward, safety, director and RigCore (docs/design.md §4).
add_library(heave_rig_core
  src/config.cpp
  src/faults.cpp
  src/drivers.cpp
  src/devices_config.cpp
  src/device_boot.cpp
  src/drive_control.cpp
  src/centering_controller.cpp
  src/policy_table.cpp
  src/control_law.cpp
  src/reward_calculator.cpp
  src/safety.cpp
  src/director.cpp
  src/rig_core.cpp
  src/rig_core_link.cpp
)
target_include_directories(heave_rig_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(heave_rig_core PUBLIC heave_common heave_canopen heave_config heave_lcmtypes
                      PRIVATE heave_warnings)
