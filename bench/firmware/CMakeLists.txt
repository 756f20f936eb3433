# heave-rig benchmarks: tick compute time and the closed-loop simulated-time ratio.
add_executable(firmware_bench firmware_bench.cpp)
target_link_libraries(firmware_bench PRIVATE heave_simrig benchmark::benchmark heave_warnings)
