# Topic types of a Singularis deployment.
#
# The IDL files here are compiled by fastddsgen at build time (never committed): the generated C++
# types and their TopicDataType support form the shared library singularis_idl
# (singularis::idl), included as <singularis/msg/JointState.h> and so on. The IDL text of every
# file is also embedded in the library, so that a program can describe each type at run time
# (singularis::msg::idlText, for the MCAP recorder's omgidl schemas).
find_package(fastcdr REQUIRED)
find_package(fastrtps REQUIRED)
find_program(SINGULARIS_FASTDDSGEN fastddsgen REQUIRED)

# Every IDL file, dependencies first (Common.idl is included by all the others).
set(SINGULARIS_IDL_NAMES
  Common
  JointState
  JointTorqueCommand
  ModelState
  RegionState
  TaskReference
  TrajectoryGoal
  ComponentStatus
  ControllerSwitch
  ProcessState
)

set(idl_gen_dir ${CMAKE_CURRENT_BINARY_DIR}/generated/singularis/msg)
set(idl_files "")
set(idl_outputs "")
set(idl_sources "")
foreach(name IN LISTS SINGULARIS_IDL_NAMES)
  list(APPEND idl_files ${CMAKE_CURRENT_SOURCE_DIR}/${name}.idl)
  list(APPEND idl_outputs
    ${idl_gen_dir}/${name}.h ${idl_gen_dir}/${name}.cxx
    ${idl_gen_dir}/${name}PubSubTypes.h ${idl_gen_dir}/${name}PubSubTypes.cxx)
  list(APPEND idl_sources ${idl_gen_dir}/${name}.cxx ${idl_gen_dir}/${name}PubSubTypes.cxx)
endforeach()

# One fastddsgen run (one JVM start) for all files; -replace so that a changed IDL regenerates.
add_custom_command(
  OUTPUT ${idl_outputs}
  COMMAND ${CMAKE_COMMAND} -E make_directory ${idl_gen_dir} ${CMAKE_CURRENT_BINARY_DIR}/fastddsgen-tmp
  COMMAND ${SINGULARIS_FASTDDSGEN} -replace -d ${idl_gen_dir} -t ${CMAKE_CURRENT_BINARY_DIR}/fastddsgen-tmp
          -I ${CMAKE_CURRENT_SOURCE_DIR} ${idl_files}
  DEPENDS ${idl_files}
  WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}
  COMMENT "fastddsgen: generating the Singularis topic types"
  VERBATIM)

# The IDL text of every file, embedded as raw string literals (regenerated when an IDL changes:
# the files are configure dependencies).
set(SINGULARIS_IDL_TABLE "")
foreach(name IN LISTS SINGULARIS_IDL_NAMES)
  file(READ ${CMAKE_CURRENT_SOURCE_DIR}/${name}.idl idl_text)
  string(FIND "${idl_text}" ")singularis_idl\"" bad_delimiter)
  if(NOT bad_delimiter EQUAL -1)
    message(FATAL_ERROR "${name}.idl contains the raw-string delimiter )singularis_idl\"")
  endif()
  string(APPEND SINGULARIS_IDL_TABLE "    {\"${name}.idl\", R\"singularis_idl(${idl_text})singularis_idl\"},\n")
endforeach()
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${idl_files} ${CMAKE_CURRENT_SOURCE_DIR}/src/idl_files.cpp.in)
configure_file(src/idl_files.cpp.in ${CMAKE_CURRENT_BINARY_DIR}/idl_files.cpp @ONLY)

add_library(singularis_idl SHARED ${idl_sources} src/idl_text.cpp ${CMAKE_CURRENT_BINARY_DIR}/idl_files.cpp)
add_library(singularis::idl ALIAS singularis_idl)
target_include_directories(singularis_idl PUBLIC
  ${CMAKE_CURRENT_SOURCE_DIR}/include
  ${CMAKE_CURRENT_BINARY_DIR}/generated)
target_link_libraries(singularis_idl PUBLIC fastrtps fastcdr)
target_compile_features(singularis_idl PUBLIC cxx_std_17)
# The generated code is eProsima's template output, not ours: compile it without our warnings.
set_source_files_properties(${idl_sources} PROPERTIES COMPILE_OPTIONS "-w")
target_include_directories(singularis_idl PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
