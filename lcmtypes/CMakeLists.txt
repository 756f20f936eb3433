file(GLOB HEAVE_LCM_FILES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/heave/*.lcm)
heave_lcm_generate(TARGET heave_lcmtypes PACKAGE heave LCM_FILES ${HEAVE_LCM_FILES})
# lcm-gen's code for a struct holding another (raw_batch_t's raw_sample_t) compares a void* with a
# function pointer, which -Wpedantic -Werror refuses: its headers are the library's, not ours, so
# they are included as system headers (no warnings, no clang-tidy findings in them).
set_property(TARGET heave_lcmtypes APPEND PROPERTY INTERFACE_SYSTEM_INCLUDE_DIRECTORIES
                                                   ${CMAKE_CURRENT_BINARY_DIR}/generated)

# lcm-spy and lcm-logplayer-gui that know our messages (docs/monitor.md §5): heave_lcmtypes.jar from
# lcm-gen --java, built when Debian's liblcm-java (lcm.jar) and a JDK are there (scripts/setup.sh
# installs both); scripts/spy.sh puts it on their classpath.
find_package(Java 11 COMPONENTS Development QUIET)
find_file(LCM_JAR lcm.jar PATHS /usr/share/java NO_DEFAULT_PATH)
if(NOT Java_FOUND OR NOT LCM_JAR)
  message(STATUS "heave_lcmtypes.jar skipped: needs a JDK (default-jdk-headless) and lcm.jar (liblcm-java)")
  return()
endif()
include(UseJava)
set(java_dir ${CMAKE_CURRENT_BINARY_DIR}/java)
set(java_sources)
foreach(lcm_file IN LISTS HEAVE_LCM_FILES)
  get_filename_component(stem ${lcm_file} NAME_WE)
  list(APPEND java_sources ${java_dir}/heave/${stem}.java)
endforeach()
add_custom_command(OUTPUT ${java_sources}
  COMMAND ${LCM_GEN_EXECUTABLE} --java --jpath ${java_dir} ${HEAVE_LCM_FILES}
  DEPENDS ${HEAVE_LCM_FILES}
  COMMENT "lcm-gen --java heave/*.lcm"
  VERBATIM)
add_jar(heave_lcmtypes_jar SOURCES ${java_sources} INCLUDE_JARS ${LCM_JAR} OUTPUT_NAME heave_lcmtypes)
set(HEAVE_LCMTYPES_JAR ${CMAKE_CURRENT_BINARY_DIR}/heave_lcmtypes.jar CACHE INTERNAL "lcm-gen --java's jar")
