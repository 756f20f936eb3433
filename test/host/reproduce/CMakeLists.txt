# heave_reproduce: one test file per figure on the --quick data (each runs its figure), the runner,
# and `heave reproduce --quick` end to end (docs/reproduce.md). Labelled reproduce and learning:
# learning outcomes, which the sanitizer run leaves out (CMakePresets.json, asan).
heave_add_test(NAME reproduce_test
  SOURCES reproduce_test.cpp fig_3_3_test.cpp fig_4_1a_test.cpp fig_4_1b_test.cpp fig_4_2_test.cpp fig_4_3_test.cpp fig_4_4_test.cpp
          fig_5_1_test.cpp fig_5_2_test.cpp fig_5_3_test.cpp fig_5_4_test.cpp
  LIBS heave_reproduce LABELS reproduce learning)
add_test(NAME reproduce.quick
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/reproduce_quick_test.sh $<TARGET_FILE:heave> ${CMAKE_CURRENT_BINARY_DIR}/quick)
set_tests_properties(reproduce.quick PROPERTIES LABELS "reproduce;learning" TIMEOUT 300)
