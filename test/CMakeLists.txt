include(GoogleTest)
# heave_add_test(NAME name SOURCES a.cpp ... LIBS lib ... [LABELS l ...])
# A source that is not there stops the configure step: a test never vanishes silently.
function(heave_add_test)
  cmake_parse_arguments(ARG "" "NAME" "SOURCES;LIBS;LABELS" ${ARGN})
  foreach(src ${ARG_SOURCES})
    if(NOT IS_ABSOLUTE ${src})
      set(src ${CMAKE_CURRENT_SOURCE_DIR}/${src})
    endif()
    if(NOT EXISTS ${src})
      message(FATAL_ERROR "heave_add_test(${ARG_NAME}): no source file ${src}")
    endif()
  endforeach()
  add_executable(${ARG_NAME} ${ARG_SOURCES})
  # In a cross tree, test/cross/CMakeLists.txt labels the rig's test directories `cross`.
  target_link_libraries(${ARG_NAME} PRIVATE ${ARG_LIBS} GTest::gtest GTest::gtest_main GTest::gmock heave_warnings)
  gtest_discover_tests(${ARG_NAME} DISCOVERY_TIMEOUT 60 TEST_LIST ${ARG_NAME}_TESTS)
  # Not PROPERTIES LABELS: GoogleTest's script flattens a list there into separate arguments and
  # only the first label survives. A ctest include file run after gtest's labels the discovered list.
  if(ARG_LABELS)
    set(labels_file "${CMAKE_CURRENT_BINARY_DIR}/${ARG_NAME}_labels.cmake")
    file(WRITE "${labels_file}"
         "if(${ARG_NAME}_TESTS)\n  set_tests_properties(\${${ARG_NAME}_TESTS} PROPERTIES LABELS \"${ARG_LABELS}\")\nendif()\n")
    set_property(DIRECTORY APPEND PROPERTY TEST_INCLUDE_FILES "${labels_file}")
  endif()
endfunction()

# Counting operator new for the tests that show a path allocation-free (allocation_counter.hpp).
add_library(heave_allocation_counter OBJECT support/allocation_counter.cpp)
target_include_directories(heave_allocation_counter PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/support/include)
target_link_libraries(heave_allocation_counter PRIVATE heave_warnings)

# One folder per library (the library's own units), then the suites that cross libraries.
set(HEAVE_TEST_DIRS common canopen config auth sim firmware/core firmware/io simrig)
if(HEAVE_BUILD_HOST)
  list(APPEND HEAVE_TEST_DIRS host/learning host/session host/monitor host/bench host/sysid)
  list(APPEND HEAVE_TEST_DIRS host/cartpole host/reproduce)  # heave reproduce (docs/reproduce.md)
endif()
list(APPEND HEAVE_TEST_DIRS cli integration e2e vm browser lcmtypes hardening deploy cross format)
foreach(dir ${HEAVE_TEST_DIRS})
  add_subdirectory(${dir})
endforeach()
