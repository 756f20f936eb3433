# heave_sim: the plant (rig mechanics, hydrodynamics, sensors), its plant files, the CAN device
# emulation and the prescribed runs; and heave-sim. Depends on heave_common, heave_config (the plant
# files' TOML) and Eigen only, never on the firmware or the host (docs/design.md §2).

# The shipped plant files, built in (shipped_plant(), docs/sim.md §5): each becomes a raw string
# literal in a generated source, so the installed binaries read no file. Editing one re-runs the
# configure step, which regenerates the source.
foreach(wing rigid rubber pitching)
  set(plant_file ${CMAKE_CURRENT_SOURCE_DIR}/plants/${wing}.toml)
  string(TOUPPER ${wing} WING)
  file(READ ${plant_file} HEAVE_PLANT_${WING})
  string(FIND "${HEAVE_PLANT_${WING}}" ")heave_plant\"" raw_string_end)
  if(NOT raw_string_end EQUAL -1)
    message(FATAL_ERROR "${plant_file} contains )heave_plant\", which ends the raw string it is built into: reword it")
  endif()
  set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${plant_file})
endforeach()
configure_file(src/shipped_plants.cpp.in ${CMAKE_CURRENT_BINARY_DIR}/generated/shipped_plants.cpp @ONLY)

add_library(heave_sim
  src/plant.cpp
  src/plant_drive.cpp
  src/plant_file.cpp
  ${CMAKE_CURRENT_BINARY_DIR}/generated/shipped_plants.cpp
  src/wing_params.cpp
  src/prescribed_run.cpp
  src/device_emulator.cpp
  src/fault_spec.cpp
)
target_include_directories(heave_sim PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(heave_sim PUBLIC heave_common heave_canopen Eigen3::Eigen PRIVATE heave_config heave_warnings)
# -O3 (not in Debug builds): a 1000-flap run takes 6 % less than at -O2 (docs/sim.md §4); no
# -ffast-math, so the same bits.
target_compile_options(heave_sim PRIVATE $<$<NOT:$<CONFIG:Debug>>:-O3>)

add_executable(heave-sim app/heave_sim_main.cpp)
target_link_libraries(heave-sim PRIVATE heave_sim heave_common heave_canopen heave_version CLI11::CLI11 heave_warnings)
