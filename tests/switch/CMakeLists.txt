# Controller switching end to end with the robot components: the lockstep soak test (1,000 random
# switches between three controllers over DDS, checked at the plant) and `singularis switch`
# against the realtime controller swap split over three processes.
add_executable(test_switch_soak test_switch_soak.cpp)
target_link_libraries(test_switch_soak PRIVATE singularis::framework nlohmann_json::nlohmann_json GTest::gtest_main)
target_compile_definitions(test_switch_soak PRIVATE
  SOAK_PLUGIN_DIR="${CMAKE_LIBRARY_OUTPUT_DIRECTORY}"
  SOAK_DEPLOY_DIR="${PROJECT_SOURCE_DIR}/deploy"
  SOAK_DIR="${CMAKE_CURRENT_SOURCE_DIR}")
add_dependencies(test_switch_soak singularis_components)
gtest_discover_tests(test_switch_soak DISCOVERY_TIMEOUT 30 PROPERTIES TIMEOUT 120)

add_test(NAME switch.cli COMMAND python3 ${CMAKE_CURRENT_SOURCE_DIR}/test_switch_cli.py $<TARGET_FILE:singularis>
         ${PROJECT_SOURCE_DIR}/deploy 181)
# Three realtime processes at 1 kHz for ~30 s: run alone, so that it neither starves nor is starved by
# the other timing-sensitive tests on a 2-core machine.
set_tests_properties(switch.cli PROPERTIES TIMEOUT 180 RUN_SERIAL TRUE)
