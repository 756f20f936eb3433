# Hardening (docs/hardening.md): message signing across the link and the rig's rejection paths
# (heave_auth's own units are in test/auth). The sanitizer runs (scripts/sanitize.sh) and the fuzz
# targets (fuzz/, scripts/fuzz.sh) live elsewhere.
heave_add_test(NAME signed_link_test SOURCES signed_link_test.cpp LIBS heave_rig_io LABELS unit)
target_include_directories(signed_link_test PRIVATE ${PROJECT_SOURCE_DIR}/test/firmware)  # rig_harness.hpp

# The key's way in: rig config, heave-rig's start-up (refusal, warning, fingerprint), heave learn.
heave_add_test(NAME key_config_test SOURCES key_config_test.cpp LIBS heave_rig_core LABELS integration)
target_compile_definitions(key_config_test PRIVATE HEAVE_RIG_EXE="$<TARGET_FILE:heave-rig>"
                           HEAVE_RIG_CONFIG_FILE="${PROJECT_SOURCE_DIR}/firmware/config/rig.toml")
add_dependencies(key_config_test heave-rig)
if(TARGET heave)
  target_compile_definitions(key_config_test PRIVATE HEAVE_EXE="$<TARGET_FILE:heave>"
                             HEAVE_LEARN_CONFIG="${PROJECT_SOURCE_DIR}/host/config/learn.toml")
  add_dependencies(key_config_test heave)
endif()

if(TARGET heave_session)  # the host's signer against the rig's verifier
  heave_add_test(NAME host_signing_test SOURCES host_signing_test.cpp LIBS heave_session heave_rig_io LABELS unit)
endif()

if(TARGET heave)  # heave keygen and the key file it writes (heave_auth)
  heave_add_test(NAME keygen_test SOURCES keygen_test.cpp LIBS heave_auth LABELS integration)
  target_compile_definitions(keygen_test PRIVATE HEAVE_EXE="$<TARGET_FILE:heave>")
  add_dependencies(keygen_test heave)
endif()
