# A component plugin built out of tree against an installed Singularis (find_package(singularis)):
# the test plugin of tests/plugin_types (its own topic type from Probe.idl, two components), built
# here from the same sources with only what the installed package offers, and installed into the
# package's plugin directory (singularis_install_plugin).
cmake_minimum_required(VERSION 3.22)
project(singularis_out_of_tree LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)

find_package(singularis 0.1 REQUIRED)
if(NOT PROBE_DIR)
  message(FATAL_ERROR "set PROBE_DIR to the directory of Probe.idl and probe_plugin.cpp")
endif()

singularis_add_idl_types(singularis_test_probe_msgs
  FILES ${PROBE_DIR}/Probe.idl
  INCLUDE_DIRS ${SINGULARIS_IDL_DIR}
  HEADER_PREFIX singularis_test
  EMBED_FUNCTION singularis_test::idlFiles
  LINK singularis::idl)
add_library(singularis_test_probe MODULE ${PROBE_DIR}/probe_plugin.cpp)
target_link_libraries(singularis_test_probe PRIVATE singularis::framework singularis_test_probe_msgs)
set_target_properties(singularis_test_probe PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/plugins)
# cmake --install into the Singularis prefix: <plugin library="singularis_test_probe"/> by name.
singularis_install_plugin(singularis_test_probe TYPES singularis_test_probe_msgs)
