# heave_learning's units. Statistical checks use fixed seeds and sample sizes chosen so each
# tolerance is several standard errors wide.
foreach(unit random sampler snr reshape regression_estimate weight_perturbation weight_perturbation_antithetic weight_perturbation_feasible
        weight_perturbation_state weight_perturbation_prior momentum_estimate)
  heave_add_test(NAME host_${unit}_test SOURCES ${unit}_test.cpp LIBS heave_learning LABELS unit host)
endforeach()
# The peer optimisers (one file per optimiser; the contract they share is optimizer.hpp's).
foreach(unit optimizer ars pgpe spsa nlopt_peer)
  heave_add_test(NAME peers_${unit}_test SOURCES peers/${unit}_test.cpp LIBS heave_learning LABELS unit host)
endforeach()

# The learning subcommands: output and exit codes (2 = bad input, with a message naming it).
add_test(NAME cli_reshape_json COMMAND heave reshape --grad 10,2 --total-variance 0.1 --json)
set_tests_properties(cli_reshape_json PROPERTIES LABELS "unit;cli"
                     PASS_REGULAR_EXPRESSION "\"snr_before\": (3|2\\.99999[0-9]*|3\\.00000[0-9]*), \"snr_after\": 2[45]\\.[0-9]+")
add_test(NAME cli_snr_closed_json COMMAND heave snr closed --n 5 --phi 1 --json)
set_tests_properties(cli_snr_closed_json PROPERTIES LABELS "unit;cli"
                     PASS_REGULAR_EXPRESSION "\"eq_4_11\": 0\\.75, \"eq_4_15\": 0\\.25, \"phi\": 1, \"eq_4_14\": 0\\.5")
add_test(NAME cli_snr_mc_gaussian COMMAND heave snr mc --sampler gaussian --n 4 --samples 200000 --json)
set_tests_properties(cli_snr_mc_gaussian PROPERTIES LABELS "unit;cli" PASS_REGULAR_EXPRESSION "\"snr\": 0\\.9[789]|\"snr\": 1\\.0[0-3]")
foreach(bad "reshape;--grad;1,x;--total-variance;1" "reshape;--grad;1,1,1;--total-variance;1;--floor;0.5"
            "snr;mc;--sampler;foo;--n;3" "snr;closed;--n;1")
  string(REPLACE ";" "_" name "${bad}")
  string(REGEX REPLACE "[^A-Za-z0-9_]" "" name "${name}")
  add_test(NAME cli_bad_${name} COMMAND ${CMAKE_COMMAND} -E env $<TARGET_FILE:heave> ${bad})
  set_tests_properties(cli_bad_${name} PROPERTIES LABELS "unit;cli" WILL_FAIL TRUE)
endforeach()
