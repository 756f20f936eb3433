# libFuzzer targets (docs/hardening.md; scripts/fuzz.sh runs them). Built only by the fuzz preset:
# clang, every library instrumented with -fsanitize=fuzzer-no-link,address,undefined (from the
# preset's CMAKE_CXX_FLAGS), the targets linked with libFuzzer's main.
if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  message(FATAL_ERROR "HEAVE_BUILD_FUZZ needs clang (libFuzzer): cmake --preset fuzz")
endif()

add_custom_target(heave_fuzzers)
function(heave_add_fuzzer name)
  cmake_parse_arguments(ARG "" "" "LIBS" ${ARGN})
  add_executable(${name} ${name}.cpp)
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} heave_warnings)
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
  add_dependencies(heave_fuzzers ${name})
endfunction()

heave_add_fuzzer(fuzz_can_frames LIBS heave_common)
heave_add_fuzzer(fuzz_rig_frames LIBS heave_rig_core)
target_include_directories(fuzz_rig_frames PRIVATE ${PROJECT_SOURCE_DIR}/test/firmware)  # rig_mock.hpp
heave_add_fuzzer(fuzz_policy_handler LIBS heave_rig_io heave_auth)
heave_add_fuzzer(fuzz_command_handler LIBS heave_rig_io heave_auth)
heave_add_fuzzer(fuzz_rig_config LIBS heave_rig_core)
heave_add_fuzzer(fuzz_waveform_validate LIBS heave_common)
heave_add_fuzzer(fuzz_canopen_sdo LIBS heave_canopen)
heave_add_fuzzer(fuzz_canopen_decoders LIBS heave_canopen)
if(TARGET heave_session)  # the host's config loader (absent from a firmware-only tree)
  heave_add_fuzzer(fuzz_learn_config LIBS heave_session)
endif()

# Writes the seed corpora under fuzz/corpus/ (checked in; rerun after a message or frame change).
add_executable(fuzz_make_seeds make_seeds.cpp)
target_link_libraries(fuzz_make_seeds PRIVATE heave_common heave_auth heave_lcmtypes heave_warnings)
