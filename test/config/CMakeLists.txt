# heave_config: the TOML section reader both configs use.
heave_add_test(NAME toml_section_test SOURCES toml_section_test.cpp LIBS heave_config LABELS unit)
