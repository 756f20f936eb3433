# Label `deploy`: the Debian packages, the systemd unit and the deploy command, without hardware
# (docs/deploy.md). The package tests need root (chroot into a throwaway Debian root).
if(CMAKE_CROSSCOMPILING OR NOT TARGET heave-rig)
  return()
endif()
# Every build says what it is: version and the git revision (cmake/Version.cmake).
add_test(NAME deploy.heave_rig_version COMMAND heave-rig --version)
set_tests_properties(deploy.heave_rig_version PROPERTIES LABELS "deploy;unit"
                     PASS_REGULAR_EXPRESSION "^heave-rig ${PROJECT_VERSION} \\(([0-9a-f]+(-dirty)?|unknown)\\)\n$")
set(pkg_dir ${CMAKE_BINARY_DIR}/packages)
set(root_cache $ENV{HEAVE_TEST_ROOT_CACHE})
if(NOT root_cache)
  set(root_cache /var/cache/heave/test-root-bookworm-amd64.tar.gz)
endif()
set(env PKG_DIR=${pkg_dir} ROOT_CACHE=${root_cache} SOURCE_DIR=${PROJECT_SOURCE_DIR} BUILD_DIR=${CMAKE_BINARY_DIR})

# Fixture: release 1 and release 2 of every package, from the built tree (cpack does not build).
add_test(NAME deploy.packages COMMAND ${CMAKE_COMMAND} -E env ${env} ${CMAKE_CURRENT_SOURCE_DIR}/build_packages.sh)
set_tests_properties(deploy.packages PROPERTIES LABELS deploy FIXTURES_SETUP heave_debs TIMEOUT 900)
# Fixture: the cached debootstrap root (downloaded once, ~80 MB; skipped without debootstrap).
add_test(NAME deploy.test_root COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/make_test_root.sh ${root_cache})
set_tests_properties(deploy.test_root PROPERTIES LABELS deploy FIXTURES_SETUP heave_root TIMEOUT 900
                     SKIP_RETURN_CODE 77)

add_executable(deploy_status_publisher status_publisher.cpp)
target_link_libraries(deploy_status_publisher PRIVATE heave_lcmtypes heave_warnings)
list(APPEND env STATUS_PUBLISHER=$<TARGET_FILE:deploy_status_publisher> HEAVE_RIG=$<TARGET_FILE:heave-rig>)
if(TARGET heave)
  list(APPEND env HEAVE=$<TARGET_FILE:heave>)
endif()
if(TARGET heave-sim)
  list(APPEND env HEAVE_SIM=$<TARGET_FILE:heave-sim>)
endif()

foreach(t package_contents unit_verify lintian install_cycle deploy_command)
  add_test(NAME deploy.${t} COMMAND ${CMAKE_COMMAND} -E env ${env} ${CMAKE_CURRENT_SOURCE_DIR}/${t}_test.sh)
  set_tests_properties(deploy.${t} PROPERTIES LABELS deploy FIXTURES_REQUIRED heave_debs SKIP_RETURN_CODE 77
                       TIMEOUT 300)
endforeach()
# lintian reads every file of both packages: 270 s measured on a 2-core machine at load 16.
set_tests_properties(deploy.lintian PROPERTIES TIMEOUT 900)
foreach(t install_cycle deploy_command)
  set_tests_properties(deploy.${t} PROPERTIES FIXTURES_REQUIRED "heave_debs;heave_root" RUN_SERIAL ON)
endforeach()
