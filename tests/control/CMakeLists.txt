add_executable(singularis_control_tests test_control.cpp test_friction.cpp)
target_link_libraries(singularis_control_tests PRIVATE singularis::control GTest::gtest GTest::gtest_main)
gtest_discover_tests(singularis_control_tests DISCOVERY_TIMEOUT 60)

add_executable(singularis_control_realtime_tests test_control_realtime.cpp)
target_link_libraries(singularis_control_realtime_tests PRIVATE singularis::control GTest::gtest GTest::gtest_main)
target_include_directories(singularis_control_realtime_tests PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)
gtest_discover_tests(singularis_control_realtime_tests DISCOVERY_TIMEOUT 60)

add_test(NAME cli.sim COMMAND python3 ${CMAKE_CURRENT_SOURCE_DIR}/test_sim_cli.py $<TARGET_FILE:singularis>)

# The method's claims (docs/method.md, README) on the realistic scenarios.
add_executable(singularis_claims_tests test_claims.cpp)
target_link_libraries(singularis_claims_tests PRIVATE singularis::sim GTest::gtest GTest::gtest_main)
gtest_discover_tests(singularis_claims_tests DISCOVERY_TIMEOUT 60)
