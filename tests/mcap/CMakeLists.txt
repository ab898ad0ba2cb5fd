# MCAP library tests (pure: no DDS), and the conformance test that reads a file written by the
# library with the reference TypeScript reader (tools/mcap-check, installed by tools/setup.sh).
add_executable(singularis_mcap_tests
  test_crc_and_bytes.cpp
  test_roundtrip.cpp
  test_damage.cpp
)
target_link_libraries(singularis_mcap_tests PRIVATE singularis::mcap GTest::gtest GTest::gtest_main)
target_include_directories(singularis_mcap_tests PRIVATE ${PROJECT_SOURCE_DIR}/tests/support
                                                         ${CMAKE_CURRENT_SOURCE_DIR})
gtest_discover_tests(singularis_mcap_tests TEST_PREFIX "mcap." DISCOVERY_TIMEOUT 60)

add_executable(mcap_conformance_writer conformance_writer.cpp)
target_link_libraries(mcap_conformance_writer PRIVATE singularis::mcap nlohmann_json::nlohmann_json)

find_program(NODE_EXECUTABLE NAMES node nodejs)
if(NOT NODE_EXECUTABLE)
  set(NODE_EXECUTABLE "NODE-NOT-FOUND")
endif()
add_test(NAME mcap.conformance_node
  COMMAND python3 ${CMAKE_CURRENT_SOURCE_DIR}/run_conformance.py
          --node ${NODE_EXECUTABLE}
          --writer $<TARGET_FILE:mcap_conformance_writer>
          --checker ${PROJECT_SOURCE_DIR}/tools/mcap-check
          --workdir ${CMAKE_CURRENT_BINARY_DIR}/conformance)
set_tests_properties(mcap.conformance_node PROPERTIES TIMEOUT 300)
