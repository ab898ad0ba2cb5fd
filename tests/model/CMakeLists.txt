add_executable(singularis_model_tests test_model.cpp)
target_link_libraries(singularis_model_tests PRIVATE singularis::model GTest::gtest GTest::gtest_main)
target_include_directories(singularis_model_tests PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)
gtest_discover_tests(singularis_model_tests DISCOVERY_TIMEOUT 60)

add_test(NAME cli.model COMMAND python3 ${CMAKE_CURRENT_SOURCE_DIR}/test_model_cli.py $<TARGET_FILE:singularis>)

add_executable(singularis_sensor_tests test_sensors.cpp)
target_link_libraries(singularis_sensor_tests PRIVATE singularis::model GTest::gtest GTest::gtest_main)
target_include_directories(singularis_sensor_tests PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)
gtest_discover_tests(singularis_sensor_tests DISCOVERY_TIMEOUT 60)

# The UR5e model against Orocos KDL (chain built from the same URDF with urdfdom) and against
# UR's published DH parameters. KDL is found as bench/CMakeLists.txt finds it (Debian's config
# exports orocos_kdl_INCLUDE_DIRS and orocos_kdl_LIBRARIES, not an imported target).
find_package(orocos_kdl REQUIRED)
add_executable(singularis_ur5e_tests test_ur5e.cpp)
target_include_directories(singularis_ur5e_tests SYSTEM PRIVATE ${orocos_kdl_INCLUDE_DIRS})
target_link_libraries(singularis_ur5e_tests PRIVATE
  singularis::model
  urdfdom::urdfdom_model
  tinyxml2::tinyxml2
  GTest::gtest
  GTest::gtest_main
  ${orocos_kdl_LIBRARIES})
target_compile_definitions(singularis_ur5e_tests PRIVATE
  SINGULARIS_UR5E_URDF="${PROJECT_SOURCE_DIR}/deploy/robots/ur5e.urdf")
gtest_discover_tests(singularis_ur5e_tests DISCOVERY_TIMEOUT 60)

# Physical sanity of URDFs: the corpus of bad_urdf/ (each file names the message it must get).
add_executable(singularis_urdf_sanity_tests test_urdf_sanity.cpp)
target_link_libraries(singularis_urdf_sanity_tests PRIVATE singularis::model GTest::gtest GTest::gtest_main)
target_compile_definitions(singularis_urdf_sanity_tests PRIVATE SINGULARIS_TEST_DIR="${CMAKE_CURRENT_SOURCE_DIR}")
gtest_discover_tests(singularis_urdf_sanity_tests DISCOVERY_TIMEOUT 60)
