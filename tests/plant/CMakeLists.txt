# Plant tests: accuracy against independent truths, safety behaviour, refusals, real-time use.
add_executable(singularis_plant_tests test_plant_accuracy.cpp test_plant_safety.cpp test_safety_monitor.cpp)
# (links ODE itself: the test calls ODE's error functions to see the plant's handlers)
target_link_libraries(singularis_plant_tests PRIVATE singularis::plant PkgConfig::ODE GTest::gtest GTest::gtest_main)
target_compile_options(singularis_plant_tests PRIVATE -O2)
gtest_discover_tests(singularis_plant_tests DISCOVERY_TIMEOUT 60)

# Its own executable: it replaces malloc to count allocations during stepping.
add_executable(singularis_plant_realtime_tests test_plant_realtime.cpp)
target_link_libraries(singularis_plant_realtime_tests PRIVATE singularis::plant GTest::gtest GTest::gtest_main)
gtest_discover_tests(singularis_plant_realtime_tests DISCOVERY_TIMEOUT 60)

if(TARGET singularis)
  add_test(NAME cli.plant COMMAND python3 ${CMAKE_CURRENT_SOURCE_DIR}/test_plant_cli.py $<TARGET_FILE:singularis>)
endif()
