# Interoperability with another DDS implementation: cyclone_peer, a Cyclone DDS C program whose
# topic types idlc generates at build time from the framework's and the robot's IDL files (into
# the build tree; -x final: every struct final, as Fast DDS 2.9's XCDR1 expects), joins the
# deployments of test_cyclone.py as their <external> endpoints. DDS domains 63-66.
set(interop_idl ${PROJECT_SOURCE_DIR}/idl/Common.idl ${PROJECT_SOURCE_DIR}/components/robot/idl/JointState.idl
                ${PROJECT_SOURCE_DIR}/components/robot/idl/JointTorqueCommand.idl
                ${PROJECT_SOURCE_DIR}/components/robot/idl/ModelState.idl)
enable_language(C)
find_package(CycloneDDS CONFIG QUIET)
find_program(INTEROP_IDLC idlc)
if(NOT CycloneDDS_FOUND OR NOT INTEROP_IDLC)
  # tools/setup.sh installs cyclonedds-dev and cyclonedds-tools: a machine without them fails
  # this test rather than skipping it.
  add_test(NAME interop.cyclone
           COMMAND sh -c "echo 'Cyclone DDS (ddsc, idlc) not found: run tools/setup.sh' >&2; exit 1")
  add_test(NAME deploy.floods
           COMMAND sh -c "echo 'Cyclone DDS (ddsc, idlc) not found: run tools/setup.sh' >&2; exit 1")
  return()
endif()

set(gen ${CMAKE_CURRENT_BINARY_DIR}/cyclone_types)
set(gen_sources)
foreach(idl ${interop_idl})
  get_filename_component(stem ${idl} NAME_WE)
  add_custom_command(
    OUTPUT ${gen}/${stem}.c ${gen}/${stem}.h
    COMMAND ${CMAKE_COMMAND} -E make_directory ${gen}
    COMMAND ${INTEROP_IDLC} -x final -Wno-implicit-extensibility -I ${PROJECT_SOURCE_DIR}/idl -o ${gen} ${idl}
    DEPENDS ${idl}
    COMMENT "idlc ${stem}.idl (Cyclone DDS C types)")
  list(APPEND gen_sources ${gen}/${stem}.c)
endforeach()

add_executable(cyclone_peer cyclone_peer.c ${gen_sources})
target_include_directories(cyclone_peer PRIVATE ${gen})
target_link_libraries(cyclone_peer PRIVATE CycloneDDS::ddsc m)

add_test(NAME interop.cyclone
         COMMAND python3 ${CMAKE_CURRENT_SOURCE_DIR}/test_cyclone.py $<TARGET_FILE:singularis>
                 $<TARGET_FILE:cyclone_peer> ${PROJECT_SOURCE_DIR}/deploy ${CMAKE_CURRENT_SOURCE_DIR}/cyclone_hold.xml 63)
set_tests_properties(interop.cyclone PROPERTIES TIMEOUT 600)

# A foreign writer cannot displace the deployment's command (tests/robot/test_floods.py): floods of
# `torque` from intruder (Fast DDS, tests/robot), cyclone_peer and a second deployment beside the
# realtime split. Domain 227.
add_test(NAME deploy.floods
         COMMAND python3 ${PROJECT_SOURCE_DIR}/tests/robot/test_floods.py $<TARGET_FILE:singularis> $<TARGET_FILE:intruder>
                 $<TARGET_FILE:cyclone_peer> ${PROJECT_SOURCE_DIR}/deploy 227)
set_tests_properties(deploy.floods PROPERTIES TIMEOUT 400)
