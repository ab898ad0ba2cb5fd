# A plugin that brings its own topic type (Probe.idl), built with singularis_add_idl_types exactly
# as an out-of-tree plugin would, and its end-to-end test: deployed, recorded, replayed, decoded by
# tools/mcap-check. DDS domains 230 and 231.
singularis_add_idl_types(singularis_test_probe_msgs
  FILES Probe.idl
  INCLUDE_DIRS ${SINGULARIS_IDL_DIR}
  HEADER_PREFIX singularis_test
  EMBED_FUNCTION singularis_test::idlFiles
  LINK singularis::idl)

set(probe_plugin_dir ${CMAKE_CURRENT_BINARY_DIR}/plugins)
add_library(singularis_test_probe MODULE probe_plugin.cpp)
target_link_libraries(singularis_test_probe PRIVATE singularis::framework singularis_test_probe_msgs)
set_target_properties(singularis_test_probe PROPERTIES PREFIX "lib" LIBRARY_OUTPUT_DIRECTORY ${probe_plugin_dir})
singularis_plugin_manifest(singularis_test_probe)

add_test(NAME plugin_types.record_replay
         COMMAND python3 ${CMAKE_CURRENT_SOURCE_DIR}/test_plugin_types.py $<TARGET_FILE:singularis>
                 ${CMAKE_CURRENT_SOURCE_DIR} ${probe_plugin_dir} ${PROJECT_SOURCE_DIR}/tools/mcap-check/check.mjs 230)
set_tests_properties(plugin_types.record_replay PROPERTIES TIMEOUT 300)
