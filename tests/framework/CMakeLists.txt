# Tests of the DDS component framework: parameters, statistics, IDL text, QoS profiles, deployment
# validation (a corpus of bad files, each with its expected message), the runtime end to end over
# real DDS entities, and plugins built here, outside components/, loaded by naming their library.

# Component libraries built in the test tree, into their own directory.
set(fwtest_plugin_dir ${CMAKE_CURRENT_BINARY_DIR}/plugins)
foreach(plugin toy_plugin:singularis_test_toys not_a_plugin:singularis_test_notaplugin wrong_abi:singularis_test_wrongabi
               note_only:singularis_test_noteonly mismatched_abi:singularis_test_mismatchedabi)
  string(REPLACE ":" ";" parts ${plugin})
  list(GET parts 0 source)
  list(GET parts 1 target)
  add_library(${target} MODULE plugin/${source}.cpp)
  target_link_libraries(${target} PRIVATE singularis::framework singularis::robot_msgs)
  set_target_properties(${target} PROPERTIES PREFIX "lib" LIBRARY_OUTPUT_DIRECTORY ${fwtest_plugin_dir})
endforeach()
# (the others cannot be loaded, so the build cannot describe them: the tests write their manifests)
singularis_plugin_manifest(singularis_test_toys)

find_program(FWTEST_FASTDDSGEN fastddsgen)

# Runs one process of a deployment (the other side of the two-process test).
add_executable(framework_test_host process_host.cpp)
target_link_libraries(framework_test_host PRIVATE singularis::framework singularis::robot_msgs)
target_compile_definitions(framework_test_host PRIVATE FWTEST_PLUGIN_DIR="${fwtest_plugin_dir}")

add_executable(singularis_framework_tests
  test_parameters.cpp
  test_atomic_file.cpp
  test_stats.cpp
  test_idl.cpp
  test_qos.cpp
  test_validation.cpp
  test_runtime.cpp
  test_plugin.cpp
  test_harness.cpp
  test_switch.cpp
  test_participant.cpp
  test_foreign_writers.cpp
  test_external.cpp
)
target_link_libraries(singularis_framework_tests PRIVATE singularis::framework singularis::robot_msgs GTest::gtest
                                                         GTest::gtest_main)
target_compile_definitions(singularis_framework_tests PRIVATE
  FWTEST_DIR="${CMAKE_CURRENT_SOURCE_DIR}"
  FWTEST_PLUGIN_DIR="${fwtest_plugin_dir}"
  FWTEST_PROFILES="${CMAKE_CURRENT_SOURCE_DIR}/../../deploy/profiles/singularis-qos.xml"
  FWTEST_FASTDDSGEN="${FWTEST_FASTDDSGEN}"
  FWTEST_WORK_DIR="${CMAKE_CURRENT_BINARY_DIR}"
  FWTEST_HOST="$<TARGET_FILE:framework_test_host>")
add_dependencies(singularis_framework_tests singularis_test_toys singularis_test_notaplugin singularis_test_wrongabi
                 singularis_test_noteonly singularis_test_mismatchedabi
                 framework_test_host)
gtest_discover_tests(singularis_framework_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 60)

# Its own executable: it replaces operator new to count allocations inside update().
add_executable(singularis_framework_rt_tests test_realtime.cpp)
target_link_libraries(singularis_framework_rt_tests PRIVATE singularis::framework singularis::robot_msgs GTest::gtest
                                                            GTest::gtest_main)
target_compile_definitions(singularis_framework_rt_tests PRIVATE
  FWTEST_PROFILES_DIR="${CMAKE_CURRENT_SOURCE_DIR}/../../deploy/profiles")
gtest_discover_tests(singularis_framework_rt_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 60)

# Scheduling and memory locking as the kernel sees them: its own executable (a process's scheduling
# and locked memory stay with the test process). DDS domains 170..175.
add_executable(singularis_framework_sched_tests test_scheduling.cpp)
target_link_libraries(singularis_framework_sched_tests PRIVATE singularis::framework singularis::robot_msgs GTest::gtest
                                                               GTest::gtest_main)
target_compile_definitions(singularis_framework_sched_tests PRIVATE
  FWTEST_DIR="${CMAKE_CURRENT_SOURCE_DIR}"
  FWTEST_PLUGIN_DIR="${fwtest_plugin_dir}")
gtest_discover_tests(singularis_framework_sched_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 60 SKIP_REGULAR_EXPRESSION "\\[  SKIPPED \\]")

# The process supervisor over real child processes: the built singularis program running the
# processes of supervised/three_processes.xml (toy plugin components), and shell children.
add_executable(singularis_supervisor_tests test_supervisor.cpp)
target_link_libraries(singularis_supervisor_tests PRIVATE singularis::framework GTest::gtest GTest::gtest_main)
target_compile_definitions(singularis_supervisor_tests PRIVATE
  FWTEST_DIR="${CMAKE_CURRENT_SOURCE_DIR}"
  FWTEST_PLUGIN_DIR="${fwtest_plugin_dir}"
  FWTEST_SINGULARIS="$<TARGET_FILE:singularis>")
add_dependencies(singularis_supervisor_tests singularis singularis_test_toys)
gtest_discover_tests(singularis_supervisor_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 120)
