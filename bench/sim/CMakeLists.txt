# Plant speed: step cost per wing and mode, and simulated seconds per wall second (goal 10,000x).
add_executable(bench_plant plant_bench.cpp)
target_link_libraries(bench_plant PRIVATE heave_sim benchmark::benchmark heave_warnings)
