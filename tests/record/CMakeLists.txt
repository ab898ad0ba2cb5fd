# Recording, replaying and analysing DDS traffic (singularis record / replay / analyze,
# deploy --record), end to end, with the Node MCAP reader of tools/mcap-check as the independent
# decoder. Each test has its own DDS domains (200..229).
set(_modes lockstep split realtime recover replay badinput ur5e)
set(_domain 200)
foreach(_mode ${_modes})
  add_test(NAME record.${_mode}
           COMMAND python3 ${CMAKE_CURRENT_SOURCE_DIR}/test_record_cli.py $<TARGET_FILE:singularis>
                   ${PROJECT_SOURCE_DIR}/deploy ${CMAKE_CURRENT_SOURCE_DIR}
                   ${PROJECT_SOURCE_DIR}/tools/mcap-check/check.mjs ${_mode} ${_domain})
  set_tests_properties(record.${_mode} PROPERTIES TIMEOUT 300)
  math(EXPR _domain "${_domain} + 3")
endforeach()

# Recordings Foxglove shows fully (the URDF, /joint_states, /tf, --log-time sim) and singularis
# info, against the Node reader (tests/record/test_foxglove.py). DDS domains 195..198.
set(_domain 195)
foreach(_mode robot simtime info badinput)
  add_test(NAME foxglove.${_mode}
           COMMAND python3 ${CMAKE_CURRENT_SOURCE_DIR}/test_foxglove.py $<TARGET_FILE:singularis>
                   ${PROJECT_SOURCE_DIR}/deploy ${PROJECT_SOURCE_DIR}/tools/mcap-check/check.mjs ${_mode} ${_domain})
  set_tests_properties(foxglove.${_mode} PROPERTIES TIMEOUT 300)
  math(EXPR _domain "${_domain} + 1")
endforeach()

# Types on the wire (singularis/types): a TypeAdvertiser's descriptions learned by a TypeCatalog,
# and the descriptions it refuses. DDS domain 151.
add_executable(test_type_catalog test_type_catalog.cpp)
target_link_libraries(test_type_catalog PRIVATE singularis::record singularis::robot_msgs GTest::gtest_main)
gtest_discover_tests(test_type_catalog DISCOVERY_TIMEOUT 30 PROPERTIES TIMEOUT 120)
