# heave_bench: the learning benchmark harness (heave bench learn, heave evaluate): tasks, the
# peer-optimiser runs, reports and the offline yardsticks (docs/benchmarks.md).
add_library(heave_bench
  src/tasks.cpp
  src/learn.cpp
  src/report.cpp
  src/evaluate_service.cpp
  src/yardsticks.cpp
  src/fig44_protocol.cpp
  src/model_prior.cpp  # heave learn / heave demo --prior (docs/design.md §6.5)
  src/optimum_tracker.cpp
)
target_include_directories(heave_bench PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(heave_bench PUBLIC heave_simrig heave_session heave_learning heave_sim heave_common
                      PRIVATE heave_warnings)
