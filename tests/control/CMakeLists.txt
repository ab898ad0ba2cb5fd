add_executable(singularis_control_tests test_control.cpp test_friction.cpp test_singularity_type.cpp)
target_link_libraries(singularis_control_tests PRIVATE singularis::control GTest::gtest GTest::gtest_main)
gtest_discover_tests(singularis_control_tests DISCOVERY_TIMEOUT 60)

add_executable(singularis_control_realtime_tests test_control_realtime.cpp)
target_link_libraries(singularis_control_realtime_tests PRIVATE singularis::control GTest::gtest GTest::gtest_main)
target_include_directories(singularis_control_realtime_tests PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)
gtest_discover_tests(singularis_control_realtime_tests DISCOVERY_TIMEOUT 60)

add_test(NAME cli.sim COMMAND python3 ${CMAKE_CURRENT_SOURCE_DIR}/test_sim_cli.py $<TARGET_FILE:singularis>)

# The method's claims (docs/method.md, docs/results.md, README) on the realistic scenarios.
add_executable(singularis_claims_tests test_claims.cpp)
target_link_libraries(singularis_claims_tests PRIVATE singularis::sim GTest::gtest GTest::gtest_main)
gtest_discover_tests(singularis_claims_tests DISCOVERY_TIMEOUT 60)

# The scenario families of the held-out benchmark and their path check.
add_executable(singularis_families_tests test_families.cpp)
target_link_libraries(singularis_families_tests PRIVATE singularis::control GTest::gtest GTest::gtest_main)
gtest_discover_tests(singularis_families_tests DISCOVERY_TIMEOUT 60)

# The torque-step metrics recomputed by brute force from sim CSVs (independent Python).
add_test(NAME cli.torque_steps_csv COMMAND python3 ${CMAKE_CURRENT_SOURCE_DIR}/test_torque_steps_csv.py $<TARGET_FILE:singularis>)

# The held-out benchmark on a fixed test-seed subset: 10 paths of every family, blend and paper.
add_test(NAME cli.benchmark COMMAND python3 ${CMAKE_CURRENT_SOURCE_DIR}/test_benchmark_cli.py $<TARGET_FILE:singularis>)
set_tests_properties(cli.benchmark PROPERTIES TIMEOUT 300)

# The benchmark runner's C++ API (a record is a path's scenario run alone; the summary).
add_executable(singularis_benchmark_tests test_benchmark.cpp)
target_link_libraries(singularis_benchmark_tests PRIVATE singularis::sim GTest::gtest GTest::gtest_main)
gtest_discover_tests(singularis_benchmark_tests DISCOVERY_TIMEOUT 60)
