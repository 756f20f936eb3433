# heave-rig: its I/O-free core (core/, heave_rig_core), the I/O around it (io/, heave_rig_io) and
# the executable (app/). docs/design.md §2 and §4.
add_subdirectory(core)
add_subdirectory(io)

add_executable(heave-rig app/main.cpp)
target_link_libraries(heave-rig PRIVATE heave_rig_io heave_canopen heave_version CLI11::CLI11 heave_warnings)
