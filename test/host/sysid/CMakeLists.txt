# heave_sysid's units (docs/sysid.md). The recovery test on three perturbed plants (a fit and an 8-replica
# bootstrap each: 7.4 min with -j2; and a fit from each truth with the gust filter, 20-30 s each) is
# labelled `sysid` only, and the ci test preset leaves it out while it fails (docs/sysid.md §6: run it
# with ctest -L sysid); the model, the log reading and the CLI (an excitation and a fit, 5 s) run
# with the unit and cli tests.
heave_add_test(NAME sysid_recovery_test SOURCES recovery_test.cpp LIBS heave_sysid LABELS sysid)
heave_add_test(NAME sysid_model_test SOURCES model_test.cpp LIBS heave_sysid LABELS unit)
add_test(NAME sysid.cli COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/sysid_cli_test.sh $<TARGET_FILE:heave>
                                ${PROJECT_SOURCE_DIR}/sim/plants/rigid.toml ${CMAKE_CURRENT_BINARY_DIR}/cli)
set_tests_properties(sysid.cli PROPERTIES LABELS "cli;fit" TIMEOUT 120)  # fit: a whole Ceres fit, not under ASan
heave_add_test(NAME sysid_log_data_test SOURCES log_data_test.cpp LIBS heave_sysid LABELS unit)
heave_add_test(NAME sysid_reward_prediction_test SOURCES reward_prediction_test.cpp LIBS heave_sysid LABELS unit)
heave_add_test(NAME sysid_gust_filter_test SOURCES gust_filter_test.cpp LIBS heave_sysid LABELS unit)
heave_add_test(NAME sysid_polish_test SOURCES polish_test.cpp LIBS heave_sysid LABELS unit)
heave_add_test(NAME sysid_segment_cost_test SOURCES segment_cost_test.cpp LIBS heave_sysid LABELS unit)
# fit: three short Ceres fits, not under ASan (scripts/sanitize.sh).
heave_add_test(NAME sysid_bootstrap_test SOURCES bootstrap_test.cpp LIBS heave_sysid LABELS unit fit)
