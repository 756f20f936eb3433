# heave_lcmtypes.jar (lcm-gen --java; lcmtypes/CMakeLists.txt) decodes the messages heave logs.
if(TARGET heave_lcmtypes_jar AND TARGET heave)
  add_test(NAME lcmtypes.java_decodes_logged_trials
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/java_decode_test.sh $<TARGET_FILE:heave> ${HEAVE_LCMTYPES_JAR}
                   ${CMAKE_CURRENT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/java_decode)
  set_tests_properties(lcmtypes.java_decodes_logged_trials PROPERTIES LABELS "lcmtypes;java" TIMEOUT 120)
endif()
