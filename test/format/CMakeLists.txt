# The whole tree is formatted by .clang-format: any diff fails (scripts/format.sh rewrites in place).
if(NOT CMAKE_CROSSCOMPILING)
  add_test(NAME format.clang_format COMMAND ${PROJECT_SOURCE_DIR}/scripts/format.sh --check)
  set_tests_properties(format.clang_format PROPERTIES LABELS format TIMEOUT 300)
endif()
