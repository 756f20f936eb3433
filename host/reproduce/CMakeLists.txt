# heave_reproduce: `heave reproduce`, the thesis' figures regenerated, one source file per figure
# (docs/reproduce.md).
add_library(heave_reproduce
  src/figures.cpp
  src/reproduce.cpp
  src/gnuplot.cpp
  src/parallel.cpp
  src/learning_run.cpp
  src/fig_3_3.cpp
  src/fig_4_1a.cpp
  src/fig_4_1b.cpp
  src/fig_4_2.cpp
  src/fig_4_3.cpp
  src/fig_4_4.cpp
  src/fig_5_1.cpp
  src/fig_5_2.cpp
  src/fig_5_3.cpp
  src/fig_5_4.cpp
)
target_include_directories(heave_reproduce PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
find_package(Threads REQUIRED)
target_link_libraries(heave_reproduce PUBLIC heave_common
                      PRIVATE heave_cartpole heave_bench heave_simrig heave_session heave_learning heave_sim Threads::Threads heave_warnings)
