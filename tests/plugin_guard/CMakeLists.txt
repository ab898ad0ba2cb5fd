# No code runs from a file that is not a Singularis component library: the ELF reader of the
# plugin note on real files (GoogleTest), the plugin manifest and its digest, and the registry,
# `singularis validate`, `describe`, `deploy` and `switch --load --library` offered a library
# without the note, one with a forged note, and a genuine one whose bytes changed; the first two
# have an ELF constructor that would write a marker file (a deployment on DDS domain 232, the
# highest the CLI accepts).
set(pgtest_dir ${CMAKE_CURRENT_BINARY_DIR}/plugins)
add_library(singularis_test_evil MODULE evil.cpp)
target_link_libraries(singularis_test_evil PRIVATE singularis::framework)
set_target_properties(singularis_test_evil PROPERTIES PREFIX "lib" LIBRARY_OUTPUT_DIRECTORY ${pgtest_dir})

# The same with a forged Singularis note: only the manifest check stands before dlopen.
add_library(singularis_test_forged MODULE evil.cpp)
target_compile_definitions(singularis_test_forged PRIVATE SINGULARIS_TEST_FORGED_NOTE)
target_link_libraries(singularis_test_forged PRIVATE singularis::framework)
set_target_properties(singularis_test_forged PROPERTIES PREFIX "lib" LIBRARY_OUTPUT_DIRECTORY ${pgtest_dir})

add_executable(test_plugin_file test_plugin_file.cpp)
target_link_libraries(test_plugin_file PRIVATE singularis::framework GTest::gtest GTest::gtest_main)
target_compile_definitions(test_plugin_file PRIVATE
  PGTEST_EVIL="$<TARGET_FILE:singularis_test_evil>"
  PGTEST_GENUINE="$<TARGET_FILE:singularis_test_toys>"
  PGTEST_WRONG_ABI="$<TARGET_FILE:singularis_test_wrongabi>"
  PGTEST_TEXT="${CMAKE_CURRENT_SOURCE_DIR}/test_plugin_file.cpp"
  PGTEST_WORK_DIR="${CMAKE_CURRENT_BINARY_DIR}")
add_dependencies(test_plugin_file singularis_test_evil singularis_test_toys singularis_test_wrongabi)
gtest_discover_tests(test_plugin_file DISCOVERY_TIMEOUT 30 PROPERTIES TIMEOUT 60)

# The manifest: SHA-256 against known vectors and sha256sum, the JSON reader, the manifest reader
# on the build's manifests and on bad ones, described against loaded declarations, and the loads
# refused on a changed, forged or writable library (the forged one's constructor never runs).
add_executable(test_plugin_manifest test_plugin_manifest.cpp)
target_include_directories(test_plugin_manifest PRIVATE ${PROJECT_SOURCE_DIR}/components/framework/src)
target_link_libraries(test_plugin_manifest PRIVATE singularis::framework GTest::gtest GTest::gtest_main)
target_compile_definitions(test_plugin_manifest PRIVATE
  PGTEST_GENUINE="$<TARGET_FILE:singularis_test_toys>"
  PGTEST_FORGED="$<TARGET_FILE:singularis_test_forged>"
  PGTEST_WORK_DIR="${CMAKE_CURRENT_BINARY_DIR}")
add_dependencies(test_plugin_manifest singularis_test_forged singularis_test_toys)
gtest_discover_tests(test_plugin_manifest DISCOVERY_TIMEOUT 30 PROPERTIES TIMEOUT 60)

add_test(NAME plugin_guard.cli
         COMMAND python3 ${CMAKE_CURRENT_SOURCE_DIR}/test_plugin_guard.py $<TARGET_FILE:singularis>
                 $<TARGET_FILE:singularis_test_evil> $<TARGET_FILE:singularis_test_toys>
                 $<TARGET_FILE:singularis_test_probe> ${PROJECT_SOURCE_DIR}/deploy/profiles/singularis-qos.xml 232
                 $<TARGET_FILE:singularis_test_forged>)
set_tests_properties(plugin_guard.cli PROPERTIES TIMEOUT 180)

# With security, only the code the keystore's CA signed is loaded (DDS domain 141).
add_test(NAME plugin_guard.signature
         COMMAND python3 ${CMAKE_CURRENT_SOURCE_DIR}/test_plugin_signature.py $<TARGET_FILE:singularis>
                 $<TARGET_FILE:singularis_test_probe> $<TARGET_FILE:singularis_test_forged>
                 ${PROJECT_SOURCE_DIR}/deploy/profiles/singularis-qos.xml 226)
set_tests_properties(plugin_guard.signature PROPERTIES TIMEOUT 300)
