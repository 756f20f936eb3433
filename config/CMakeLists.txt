# heave_config: the one TOML config reader (toml++), used by heave-rig's rig.toml and heave learn's
# learn.toml; messages name the file, the key and what would be right (heave::ConfigError).
add_library(heave_config src/toml_section.cpp)
target_include_directories(heave_config PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(heave_config PUBLIC heave_common tomlplusplus::tomlplusplus PRIVATE heave_warnings)
