# Fuzz tests of every input surface, seeded and bounded (tests/fuzz/fuzz_support.py): each case a
# process of its own in a directory of its own, run in parallel; each test prints, per surface,
# cases, crashes, hangs, accepted bad inputs and left files (docs/introspection.md, "Bad input").
# DDS domain 182 (100-111 are deploy.equivalence's).
add_test(NAME fuzz.cli COMMAND python3 ${CMAKE_CURRENT_SOURCE_DIR}/test_cli_fuzz.py $<TARGET_FILE:singularis> ${PROJECT_SOURCE_DIR} 182)
set_tests_properties(fuzz.cli PROPERTIES TIMEOUT 300)

# Bad plugin manifests beside a genuine plugin (the toy plugin of tests/framework), each refused by
# `singularis describe --plugin` with one line naming the manifest, its line and field. No DDS.
add_test(NAME fuzz.manifest COMMAND python3 ${CMAKE_CURRENT_SOURCE_DIR}/test_manifest_fuzz.py $<TARGET_FILE:singularis>
                                    $<TARGET_FILE:singularis_test_toys> 22)
set_tests_properties(fuzz.manifest PROPERTIES TIMEOUT 300)
