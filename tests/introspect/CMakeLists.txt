# Introspection (singularis describe, topic list|echo|hz): the omgidl CDR decoder against the
# fastddsgen-generated types and @foxglove/omgidl-serialization; the verbs end to end against
# running deployments (DDS domains 133..137 only); the generated component tables of
# components/robot/README.md.
add_executable(test_omgidl test_omgidl.cpp test_cdr_encode.cpp)
target_link_libraries(test_omgidl PRIVATE singularis::cdr singularis::framework singularis::robot_msgs GTest::gtest_main)
gtest_discover_tests(test_omgidl DISCOVERY_TIMEOUT 30 PROPERTIES TIMEOUT 60)

add_test(NAME introspect.omgidl_foxglove
         COMMAND ${CMAKE_COMMAND} -E env bash -c
                 "d=$(mktemp -d) && FOXGLOVE_CASES=$d '$<TARGET_FILE:test_omgidl>' --gtest_brief=1 >/dev/null && node '${CMAKE_CURRENT_SOURCE_DIR}/decode_with_foxglove.mjs' '${PROJECT_SOURCE_DIR}/tools/mcap-check' $d; r=$?; rm -rf $d; exit $r")
set_tests_properties(introspect.omgidl_foxglove PROPERTIES TIMEOUT 60)

add_test(NAME introspect.component_tables
         COMMAND python3 ${PROJECT_SOURCE_DIR}/tools/gen_component_tables.py --check $<TARGET_FILE:singularis>)
set_tests_properties(introspect.component_tables PROPERTIES TIMEOUT 60)

set(_domain 133)
foreach(_mode describe list echo hz controllers errors)
  add_test(NAME introspect.${_mode}
           COMMAND python3 ${CMAKE_CURRENT_SOURCE_DIR}/test_introspect_cli.py $<TARGET_FILE:singularis>
                   ${PROJECT_SOURCE_DIR} ${_mode} ${_domain})
  set_tests_properties(introspect.${_mode} PROPERTIES TIMEOUT 180)
  if(NOT _mode STREQUAL "describe")
    math(EXPR _domain "${_domain} + 1")
  endif()
endforeach()

# components/cdr is a pure library (components/README.md): no DDS header in its sources.
add_test(NAME introspect.cdr_includes_no_dds
         COMMAND bash -c "n=$(grep -rlE '#include [<\"](fastdds|fastrtps|fastcdr)/' '${PROJECT_SOURCE_DIR}/components/cdr' | wc -l); echo \"$n files of components/cdr include a Fast DDS header\"; test \"$n\" -eq 0 && test -n \"$(ls '${PROJECT_SOURCE_DIR}/components/cdr/src')\"")
set_tests_properties(introspect.cdr_includes_no_dds PROPERTIES TIMEOUT 30)

# Tools that see every topic on their own (types on the wire, docs/introspection.md): record --all,
# topic echo and topic info without a plugin, a type that cannot be learned recorded raw, the lost
# count of a recorder that started late, topic pub read by a plain Fast DDS reader. DDS domains
# 152, 153, 155, 156.
add_executable(plain_torque_reader plain_torque_reader.cpp)
target_link_libraries(plain_torque_reader PRIVATE singularis::robot_msgs singularis::idl fastrtps)
set(_domain 152)
foreach(_mode learn raw late pub)
  add_test(NAME introspect.wire_${_mode}
           COMMAND python3 ${CMAKE_CURRENT_SOURCE_DIR}/test_wire_types.py $<TARGET_FILE:singularis> ${PROJECT_SOURCE_DIR}
                   $<TARGET_FILE_DIR:singularis_test_probe> $<TARGET_FILE:foreign_commander>
                   $<TARGET_FILE:plain_torque_reader> ${_mode} ${_domain})
  set_tests_properties(introspect.wire_${_mode} PROPERTIES TIMEOUT 180)
  math(EXPR _domain "${_domain} + 1")
  if(_domain EQUAL 154)
    set(_domain 155)
  endif()
endforeach()
