# heave_bench through the CLI: `heave evaluate`'s protocol and error handling, and a tiny smoke of
# `heave bench learn` (the full benchmark is not a test: docs/benchmarks.md says how to run it).
heave_add_test(NAME bench_yardsticks_test SOURCES yardsticks_test.cpp LIBS heave_bench LABELS unit)
heave_add_test(NAME bench_tasks_test SOURCES tasks_test.cpp LIBS heave_bench LABELS unit)
heave_add_test(NAME bench_fig44_protocol_test SOURCES fig44_protocol_test.cpp LIBS heave_bench LABELS unit)
add_test(NAME bench.evaluate_protocol
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/evaluate_protocol_test.py $<TARGET_FILE:heave>)
set_tests_properties(bench.evaluate_protocol PROPERTIES LABELS cli TIMEOUT 60)
add_test(NAME bench.learn_smoke
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/learn_smoke_test.sh $<TARGET_FILE:heave>
                 ${PROJECT_SOURCE_DIR}/scripts/cmaes_driver.py ${CMAKE_CURRENT_BINARY_DIR}/learn_smoke)
set_tests_properties(bench.learn_smoke PROPERTIES LABELS cli TIMEOUT 120)
# The model prior (heave learn / heave demo --prior, docs/design.md §6.5).
heave_add_test(NAME bench_model_prior_test SOURCES model_prior_test.cpp LIBS heave_bench LABELS unit)
heave_add_test(NAME bench_prior_learning_test SOURCES prior_learning_test.cpp LIBS heave_bench LABELS unit)
# The learning-from-the-model benchmark, run by hand (docs/benchmarks.md "Learning from the model").
add_executable(prior_benchmark prior_benchmark.cpp)
target_link_libraries(prior_benchmark PRIVATE heave_bench heave_sysid heave_warnings)
target_include_directories(prior_benchmark PRIVATE ${PROJECT_SOURCE_DIR}/test/host/sysid)  # perturbed_plant.hpp
add_test(NAME bench.prior_cli COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/prior_cli_test.sh $<TARGET_FILE:heave>
                                      ${PROJECT_SOURCE_DIR}/sim/plants/rigid.toml ${CMAKE_CURRENT_BINARY_DIR}/prior_cli)
set_tests_properties(bench.prior_cli PROPERTIES LABELS "cli;learning" TIMEOUT 60)  # learning: heave demo runs
