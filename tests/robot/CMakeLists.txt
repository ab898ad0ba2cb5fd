# The shipped robot components: loaded by name from the plugin, checked against the pure
# libraries through ComponentHarness, and run as a lockstep deployment against `singularis sim`.
add_executable(test_robot_components test_components.cpp test_deployment.cpp)
target_link_libraries(test_robot_components PRIVATE
  singularis::framework singularis::robot_msgs singularis::control singularis::plant singularis::sim GTest::gtest_main)
target_compile_definitions(test_robot_components PRIVATE
  SINGULARIS_TEST_PLUGIN_DIR="${CMAKE_LIBRARY_OUTPUT_DIRECTORY}"
  SINGULARIS_TEST_DATA_DIR="${SINGULARIS_DATA_DIR}")
add_dependencies(test_robot_components singularis_components)
gtest_discover_tests(test_robot_components DISCOVERY_TIMEOUT 30 PROPERTIES TIMEOUT 60)

add_test(NAME cli.validate COMMAND python3 ${CMAKE_CURRENT_SOURCE_DIR}/test_validate_cli.py $<TARGET_FILE:singularis> ${PROJECT_SOURCE_DIR}/deploy)

# singularis deploy: every shipped lockstep deployment against singularis sim (one process and split),
# and the failure cases. Each test has its own DDS domain.
set(_domain 100)
foreach(_scenario wrist-crossing elbow-retraction shoulder-crossing wrist-hold boundary-graze ur5e-wrist-crossing)
  foreach(_layout one split)
    add_test(NAME deploy.equivalence.${_scenario}.${_layout}
             COMMAND python3 ${CMAKE_CURRENT_SOURCE_DIR}/test_deploy_cli.py $<TARGET_FILE:singularis>
                     ${PROJECT_SOURCE_DIR}/deploy equivalence ${_scenario} ${_layout} ${_domain})
    set_tests_properties(deploy.equivalence.${_scenario}.${_layout} PROPERTIES TIMEOUT 120)
    math(EXPR _domain "${_domain} + 1")
  endforeach()
endforeach()
# Domains 120-123 (the test uses its base and the next three).
add_test(NAME deploy.failures COMMAND python3 ${CMAKE_CURRENT_SOURCE_DIR}/test_deploy_cli.py $<TARGET_FILE:singularis>
         ${PROJECT_SOURCE_DIR}/deploy failures 120)
set_tests_properties(deploy.failures PROPERTIES TIMEOUT 240)
# Faults in running split deployments (kill -9, SIGSTOP longer and shorter than the lease, supervised).
# Domains 140-143. (At 121-124 they overlapped deploy.failures', which ctest runs beside it: the
# two tests' deployments on one domain matched each other's writers, and a lockstep write failed
# on the fresh-clone CI run.)
add_test(NAME deploy.faults COMMAND python3 ${CMAKE_CURRENT_SOURCE_DIR}/test_faults.py $<TARGET_FILE:singularis>
         ${PROJECT_SOURCE_DIR}/deploy 140)
set_tests_properties(deploy.faults PROPERTIES TIMEOUT 300)
# Nothing left in /dev/shm after 20 kill -9 runs in --process mode (issue 22 item 8), in a mount
# namespace of its own with a private /dev/shm (needs root; never skipped). Domain 228.
add_test(NAME deploy.shm_clean COMMAND python3 ${CMAKE_CURRENT_SOURCE_DIR}/test_shm_clean.py $<TARGET_FILE:singularis>
         ${PROJECT_SOURCE_DIR}/deploy 228)
set_tests_properties(deploy.shm_clean PROPERTIES TIMEOUT 400)
# The split deployment on three network namespaces joined by veth links (UDP only): lockstep
# metrics equal sim's, realtime figures, a link taken down (needs root; never skipped).
add_test(NAME deploy.netns COMMAND python3 ${CMAKE_CURRENT_SOURCE_DIR}/test_netns.py $<TARGET_FILE:singularis>
         ${PROJECT_SOURCE_DIR}/deploy 125)
set_tests_properties(deploy.netns PROPERTIES TIMEOUT 300)

# The realtime deployment's budgets against a run without any command (its controller never
# activated): exit status 3 and a warning per budget, supervised and as one process. Domains 176, 177.
add_test(NAME deploy.budget COMMAND python3 ${CMAKE_CURRENT_SOURCE_DIR}/test_budget_cli.py $<TARGET_FILE:singularis>
         ${PROJECT_SOURCE_DIR}/deploy 176)
set_tests_properties(deploy.budget PROPERTIES TIMEOUT 120)

# Who may write (components/framework/README.md): an intruder program writing `torque` with the
# shipped profile beside the lockstep split wrist crossing, and one reading it without
# acknowledging. Domains 188, 189.
add_executable(foreign_commander foreign_commander.cpp)
target_link_libraries(foreign_commander PRIVATE singularis::robot_msgs singularis::idl fastrtps)
add_executable(foreign_reader foreign_reader.cpp)
target_link_libraries(foreign_reader PRIVATE singularis::robot_msgs singularis::idl fastrtps)
add_test(NAME deploy.foreign_writers
         COMMAND python3 ${CMAKE_CURRENT_SOURCE_DIR}/test_foreign_cli.py $<TARGET_FILE:singularis>
                 $<TARGET_FILE:foreign_commander> $<TARGET_FILE:foreign_reader> ${PROJECT_SOURCE_DIR}/deploy 188)
set_tests_properties(deploy.foreign_writers PROPERTIES TIMEOUT 300)

# Nobody takes the arm, and nobody displaces its command (issue 22): `intruder`, a plain Fast DDS
# program with none of the framework's code, asks the shipped controller swap's switch and load
# services (refused, counted, named) and floods the realtime split's command topic; with
# cyclone_peer's flood and a second deployment. Domains 224, 225 (takeover) and 227 (floods).
# (101-106, which issue 22 suggested, are deploy.equivalence's: 100-111.)
add_executable(intruder intruder.cpp)
target_link_libraries(intruder PRIVATE singularis::robot_msgs singularis::idl fastrtps)
add_test(NAME deploy.takeover
         COMMAND python3 ${CMAKE_CURRENT_SOURCE_DIR}/test_takeover.py $<TARGET_FILE:singularis> $<TARGET_FILE:intruder>
                 ${PROJECT_SOURCE_DIR}/deploy 224)
set_tests_properties(deploy.takeover PROPERTIES TIMEOUT 300)
# deploy.floods is in tests/interop/CMakeLists.txt, beside cyclone_peer.
