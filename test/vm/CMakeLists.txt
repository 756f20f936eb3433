# The kernel's SocketCAN stack: heave-sim, heave-rig and heave learn on vcan0 inside a qemu VM that
# boots Debian 12's kernel (scripts/vm-test.sh; docs/heave-rig.md "Running on a real CAN interface").
# Once on the standard kernel, once on PREEMPT_RT. Skipped (77) where qemu or the kernel package
# cannot be had. RUN_SERIAL: each VM wants both of the machine's cores.
if(TARGET heave-sim AND TARGET heave-rig AND TARGET heave AND TARGET heave_e2e_probe AND TARGET dbc_test)
  add_executable(vm_can_probe vm_can_probe.cpp)
  target_link_libraries(vm_can_probe PRIVATE heave_common CLI11::CLI11 heave_warnings)
  foreach(flavour amd64 rt-amd64)
    add_test(NAME vm_socketcan_${flavour}
             COMMAND ${PROJECT_SOURCE_DIR}/scripts/vm-test.sh --flavour ${flavour} --build ${CMAKE_BINARY_DIR})
    set_tests_properties(vm_socketcan_${flavour} PROPERTIES LABELS "vm" TIMEOUT 900 SKIP_RETURN_CODE 77
                         RUN_SERIAL TRUE)
  endforeach()
endif()
