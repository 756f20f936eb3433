# The heave CLI: one thin file per command; the work is in the libraries (docs/design.md §2).
add_executable(heave
  main.cpp
  cli_util.cpp
  cmd_bench.cpp
  cmd_bench_fig44.cpp
  cmd_demo.cpp
  cmd_deploy.cpp
  cmd_evaluate.cpp
  cmd_keygen.cpp
  cmd_learn.cpp
  cmd_monitor.cpp
  cmd_plot.cpp
  cmd_sysid.cpp
  cmd_excite.cpp
  cmd_reproduce.cpp
  cmd_reshape.cpp
  cmd_simulate.cpp
  cmd_snr.cpp
  cmd_waveform.cpp
)
target_compile_definitions(heave PRIVATE HEAVE_VERSION="${PROJECT_VERSION}")
target_link_libraries(heave PRIVATE heave_reproduce)  # heave reproduce (docs/reproduce.md)
target_link_libraries(heave PRIVATE heave_sysid)  # heave sysid, heave excite (docs/sysid.md)
target_link_libraries(heave PRIVATE heave_bench heave_simrig heave_monitor heave_session heave_learning heave_sim heave_rig_core
                      heave_auth heave_common heave_lcmtypes lcm::lcm CLI11::CLI11 heave_warnings)
# Where the README, scripts/demo.sh and the docs say it is: <build>/host/heave.
set_target_properties(heave PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/host)
