# heave_monitor's units: the page's state, and the server over loopback HTTP fed by a run directory.
heave_add_test(NAME host_monitor_monitor_state_test SOURCES monitor_state_test.cpp
               LIBS heave_monitor nlohmann_json::nlohmann_json LABELS unit host monitor)
heave_add_test(NAME host_monitor_monitor_test SOURCES monitor_test.cpp
               LIBS heave_monitor PkgConfig::HTTPLIB nlohmann_json::nlohmann_json LABELS unit host monitor)
