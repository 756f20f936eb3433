# heave_common: the contracts shared by two or more parts (docs/design.md §2): waveform, reward,
# CAN frames and bus backends, the host -> rig message builders, the rig's shared constants
# and the error base (heave::Error).
add_library(heave_common
  src/waveform.cpp
  src/reward_integrator.cpp
  src/can_frames.cpp
  src/can_bus.cpp
  src/can_bus_inproc.cpp
  src/can_bus_unix.cpp
  src/can_bus_socketcan.cpp
)
target_include_directories(heave_common PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(heave_common PUBLIC Eigen3::Eigen PRIVATE heave_warnings)
