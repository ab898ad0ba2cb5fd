# Fuzz tests of every input surface, seeded and bounded (tests/fuzz/fuzz_support.py): each case a
# process of its own in a directory of its own, run in parallel; each test prints, per surface,
# cases, crashes, hangs, accepted bad inputs and left files (docs/introspection.md, "Bad input").
# DDS domain 182 (100-111 are deploy.equivalence's).
add_test(NAME fuzz.cli COMMAND python3 ${CMAKE_CURRENT_SOURCE_DIR}/test_cli_fuzz.py $<TARGET_FILE:singularis> ${PROJECT_SOURCE_DIR} 182)
set_tests_properties(fuzz.cli PROPERTIES TIMEOUT 300)
