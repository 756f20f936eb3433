# heave_auth: keys, tags and their verification (docs/hardening.md).
heave_add_test(NAME auth_test SOURCES auth_test.cpp LIBS heave_auth heave_lcmtypes LABELS unit)
