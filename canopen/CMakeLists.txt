# heave_canopen: CiA 301 (COB-IDs, NMT, heartbeat consumer, SDO client and server, EMCY), CiA 402
# (statusword, controlword, enabler and device state machines), the CiA 404/406 objects, and
# can-utils' candump -l logs (docs/can.md, "CANopen library"). Depends on heave_common only (the
# CAN frame and the Bus interface).
add_library(heave_canopen
  src/nmt.cpp
  src/sdo_common.cpp
  src/sdo_client.cpp
  src/sdo_server.cpp
  src/emcy.cpp
  src/cia402.cpp
  src/candump.cpp
  src/pdo.cpp
  src/slave.cpp
)
target_include_directories(heave_canopen PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
find_package(Threads REQUIRED)
target_link_libraries(heave_canopen PUBLIC heave_common Threads::Threads PRIVATE heave_warnings)
