# The plant library (rig mechanics, hydrodynamics, sensors, CAN device emulation) and heave-sim.
# Depends on heave_common and Eigen only: never on the firmware or the host.
add_library(heave_plant
  src/plant.cpp
  src/plant_drive.cpp
  src/wing_params.cpp
  src/prescribed_run.cpp
  src/device_emulator.cpp
  src/fault_spec.cpp
)
target_include_directories(heave_plant PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(heave_plant PUBLIC heave_common Eigen3::Eigen PRIVATE heave_warnings)

add_executable(heave-sim app/heave_sim_main.cpp)
target_link_libraries(heave-sim PRIVATE heave_plant heave_common CLI11::CLI11 heave_warnings)
# -O3 (not in Debug builds): a 1000-flap run takes 6 % less than at -O2 (docs/sim.md §4); no -ffast-math,
# so the same bits.
target_compile_options(heave_plant PRIVATE $<$<NOT:$<CONFIG:Debug>>:-O3>)
