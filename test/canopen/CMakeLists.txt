# heave_canopen's units (alloc_test: its own binary, heave_allocation_counter replaces the global
# operator new), and the candump logs of heave-sim and heave-rig read with python3-can.
foreach(unit cob_id nmt sdo emcy cia402 candump alloc)
  heave_add_test(NAME canopen_${unit}_test SOURCES ${unit}_test.cpp LIBS heave_canopen LABELS unit)
endforeach()
target_link_libraries(canopen_alloc_test PRIVATE heave_allocation_counter)
if(TARGET heave-sim AND TARGET heave-rig)
  add_test(NAME canopen.candump_programs
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/candump_programs_test.sh $<TARGET_FILE:heave-sim>
                   $<TARGET_FILE:heave-rig> ${CMAKE_CURRENT_BINARY_DIR}/candump_programs ${CMAKE_CURRENT_SOURCE_DIR})
  set_tests_properties(canopen.candump_programs PROPERTIES LABELS "integration" TIMEOUT 60)
endif()
# sim/eds/*.eds (configparser) and common/heave.dbc (python3-canmatrix) against docs/can.md's objects and
# default mapping, and the boot-order checker of heave-rig's candump logs (check_boot_order.py, python3-can)
# on its own correct and broken boots.
add_test(NAME canopen.eds COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/check_eds.py ${PROJECT_SOURCE_DIR}/sim/eds
                                  --dbc ${PROJECT_SOURCE_DIR}/common/heave.dbc)
add_test(NAME canopen.boot_order_selftest COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/check_boot_order.py --self-test)
set_tests_properties(canopen.eds canopen.boot_order_selftest PROPERTIES LABELS "unit" TIMEOUT 30)
