# Label `cross`: the firmware and its unit tests built for the rig's other architectures and run
# under qemu-user (docs/deploy.md).
if(CMAKE_CROSSCOMPILING)
  # Inside a cross tree (cmake/toolchains/*.cmake): ctest runs the target's binaries through
  # CMAKE_CROSSCOMPILING_EMULATOR.
  if(TARGET heave-rig)
    add_test(NAME cross.heave_rig_version COMMAND heave-rig --version)
    set_tests_properties(cross.heave_rig_version PROPERTIES LABELS cross
                         PASS_REGULAR_EXPRESSION "^heave-rig ${PROJECT_VERSION} \\(([0-9a-f]+(-dirty)?|unknown)\\)")
  endif()
  # heave_cross_tests builds just what the cross label runs: heave-rig and the unit tests of the
  # firmware, of common/ and of config/ (the sim, host and integration suites are not rig software).
  set(cross_targets)
  foreach(dir common config firmware/core firmware/io)
    get_property(targets DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/../${dir} PROPERTY BUILDSYSTEM_TARGETS)
    list(APPEND cross_targets ${targets})
  endforeach()
  if(TARGET heave-rig)
    list(APPEND cross_targets heave-rig)
  endif()
  add_custom_target(heave_cross_tests DEPENDS ${cross_targets})
  # Their tests are labelled `cross` by directory, on top of each test's own labels.
  foreach(dir common config firmware/core firmware/io)
    set_property(DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/../${dir} APPEND PROPERTY LABELS cross)
  endforeach()
else()
  # In the native tree: one test per architecture configures, builds and runs a cross tree under
  # <build>/cross-<arch> (incrementally after the first run); skipped (77) without the packages.
  foreach(arch aarch64 i686)
    add_test(NAME cross.${arch}
             COMMAND ${PROJECT_SOURCE_DIR}/scripts/cross-test.sh ${arch} ${CMAKE_BINARY_DIR}/cross-${arch})
    set_tests_properties(cross.${arch} PROPERTIES LABELS cross SKIP_RETURN_CODE 77 TIMEOUT 2400 RUN_SERIAL ON)
  endforeach()
endif()
