# Google Benchmark programs, one folder per component; each registers its own executables.
add_subdirectory(sim)
add_subdirectory(firmware)
if(HEAVE_BUILD_HOST)
  add_subdirectory(host)
endif()
