# heave_sim: the plant (rig mechanics, hydrodynamics, sensors), the CAN device emulation and the
# prescribed runs; and heave-sim. Depends on heave_common and Eigen only, never on the firmware or
# the host (docs/design.md §2).
add_library(heave_sim
  src/plant.cpp
  src/plant_drive.cpp
  src/wing_params.cpp
  src/prescribed_run.cpp
  src/device_emulator.cpp
  src/fault_spec.cpp
)
target_include_directories(heave_sim PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(heave_sim PUBLIC heave_common Eigen3::Eigen PRIVATE heave_warnings)
# -O3 (not in Debug builds): a 1000-flap run takes 6 % less than at -O2 (docs/sim.md §4); no
# -ffast-math, so the same bits.
target_compile_options(heave_sim PRIVATE $<$<NOT:$<CONFIG:Debug>>:-O3>)

add_executable(heave-sim app/heave_sim_main.cpp)
target_link_libraries(heave-sim PRIVATE heave_sim heave_common CLI11::CLI11 heave_warnings)
