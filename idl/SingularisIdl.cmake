# singularis_add_idl_types: a shared library of DDS topic types from IDL files, the way the
# framework builds its own (idl/CMakeLists.txt) and a plugin brings its own.
#
#   singularis_add_idl_types(<target>
#     FILES <a.idl> ...                # this library's IDL files
#     [INCLUDE_DIRS <dir> ...]         # where the files' other #include "X.idl" are (for the framework's
#                                      # Common.idl: ${SINGULARIS_IDL_DIR})
#     [HEADER_PREFIX <path>]           # the generated headers are <path>/X.h, <path>/XPubSubTypes.h
#     [EMBED_FUNCTION <ns>::<name>]    # the C++ function that returns the embedded IDL files
#     [LINK <target> ...])             # types libraries it builds on (singularis::idl for Common.idl)
#
# It runs fastddsgen once (one JVM) for all FILES, with -replace so that a changed IDL
# regenerates; compiles the generated code without the project's warnings (it is eProsima's
# template output); and embeds every file's text verbatim in the library, as a table that
# EMBED_FUNCTION returns (declared as `singularis::msg::IdlFiles <name>();` in namespace <ns>, in
# the generated header <HEADER_PREFIX>/<target>_idl_files.hpp). At run time
# singularis::msg::idlText(type, files) resolves the #include lines of the table against the table
# itself, then against the framework's embedded files (Common.idl, ...): that text is a type's
# self-contained omgidl schema (framework::makeTopicType takes the table).
#
# fastddsgen's headers include each other by bare file name (JointState.h: #include "Common.h"),
# so the library's public include directories are the generated root and <root>/<HEADER_PREFIX>;
# what fastddsgen writes for an included file of another library (Common.h) is removed, so that
# the bare name finds that library's header (see the custom command).
# Nothing here names a path into a source tree: the caller passes every directory.
include_guard(GLOBAL)

find_package(fastcdr REQUIRED)
find_package(fastrtps REQUIRED)
find_program(SINGULARIS_FASTDDSGEN fastddsgen REQUIRED)

function(singularis_add_idl_types target)
  cmake_parse_arguments(PARSE_ARGV 1 arg "" "HEADER_PREFIX;EMBED_FUNCTION" "FILES;INCLUDE_DIRS;LINK")
  if(arg_UNPARSED_ARGUMENTS)
    message(FATAL_ERROR "singularis_add_idl_types(${target}): unknown arguments ${arg_UNPARSED_ARGUMENTS}")
  endif()
  if(NOT arg_FILES)
    message(FATAL_ERROR "singularis_add_idl_types(${target}): FILES expects at least one .idl file")
  endif()

  set(gen_root ${CMAKE_CURRENT_BINARY_DIR}/${target}_generated)
  set(gen_dir ${gen_root})
  if(arg_HEADER_PREFIX)
    set(gen_dir ${gen_root}/${arg_HEADER_PREFIX})
  endif()
  set(tmp_dir ${CMAKE_CURRENT_BINARY_DIR}/${target}_fastddsgen_tmp)

  set(idl_files "")
  set(outputs "")
  set(sources "")
  set(include_dirs "")
  set(table "")
  foreach(file IN LISTS arg_FILES)
    get_filename_component(path ${file} ABSOLUTE BASE_DIR ${CMAKE_CURRENT_SOURCE_DIR})
    if(NOT EXISTS ${path})
      message(FATAL_ERROR "singularis_add_idl_types(${target}): no file ${path}")
    endif()
    get_filename_component(stem ${path} NAME_WE)
    get_filename_component(name ${path} NAME)
    get_filename_component(dir ${path} DIRECTORY)
    list(APPEND idl_files ${path})
    list(APPEND outputs ${gen_dir}/${stem}.h ${gen_dir}/${stem}.cxx ${gen_dir}/${stem}PubSubTypes.h
         ${gen_dir}/${stem}PubSubTypes.cxx)
    list(APPEND sources ${gen_dir}/${stem}.cxx ${gen_dir}/${stem}PubSubTypes.cxx)
    list(APPEND include_dirs ${dir})
    file(READ ${path} text)
    string(FIND "${text}" ")singularis_idl\"" bad_delimiter)
    if(NOT bad_delimiter EQUAL -1)
      message(FATAL_ERROR "${path} contains the raw-string delimiter )singularis_idl\"")
    endif()
    string(APPEND table "    {\"${name}\", R\"singularis_idl(${text})singularis_idl\"},\n")
  endforeach()
  list(APPEND include_dirs ${arg_INCLUDE_DIRS})
  list(REMOVE_DUPLICATES include_dirs)
  set(include_flags "")
  foreach(dir IN LISTS include_dirs)
    list(APPEND include_flags -I ${dir})
  endforeach()

  # fastddsgen also writes code for every file the FILES include (Common.idl: Common.h,
  # CommonPubSubTypes.h, ... in this library's directory). Those copies would shadow the headers
  # of the library that owns the included file (the framework's <singularis/msg/Common.h>), as
  # "Common.h" is found beside Probe.h first, and could differ from it (an IDL of another
  # version); nothing compiles them. They are removed after generation: the generated headers then
  # include the owner's, through its include directories (LINK).
  set(own_stems "")
  foreach(path IN LISTS idl_files)
    get_filename_component(stem ${path} NAME_WE)
    list(APPEND own_stems ${stem})
  endforeach()
  string(REPLACE ";" "," own_list "${own_stems}")
  set(shadow_script ${CMAKE_CURRENT_BINARY_DIR}/${target}_remove_shadows.cmake)
  file(WRITE ${shadow_script} "# Written by singularis_add_idl_types: removes what fastddsgen generated for included IDL files.
string(REPLACE \",\" \";\" own \"\${own}\")
file(GLOB generated \"${gen_dir}/*.h\" \"${gen_dir}/*.cxx\")
foreach(f IN LISTS generated)
  get_filename_component(stem \${f} NAME_WE)
  string(REGEX REPLACE \"PubSubTypes$\" \"\" stem \${stem})
  list(FIND own \${stem} index)
  if(index EQUAL -1)
    file(REMOVE \${f})
  endif()
endforeach()
")
  add_custom_command(
    OUTPUT ${outputs}
    COMMAND ${CMAKE_COMMAND} -E make_directory ${gen_dir} ${tmp_dir}
    COMMAND ${SINGULARIS_FASTDDSGEN} -replace -d ${gen_dir} -t ${tmp_dir} ${include_flags} ${idl_files}
    COMMAND ${CMAKE_COMMAND} -Down=${own_list} -P ${shadow_script}
    DEPENDS ${idl_files}
    WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}
    COMMENT "fastddsgen: generating the topic types of ${target}"
    VERBATIM)

  # The embedded texts (re-read when an IDL changes: the files are configure dependencies).
  set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${idl_files})
  set(function_ns "")
  set(function_name "")
  if(arg_EMBED_FUNCTION)
    string(REGEX MATCH "^(.*)::([A-Za-z_][A-Za-z0-9_]*)$" matched "${arg_EMBED_FUNCTION}")
    if(NOT matched)
      message(FATAL_ERROR "singularis_add_idl_types(${target}): EMBED_FUNCTION expects <namespace>::<name>")
    endif()
    set(function_ns ${CMAKE_MATCH_1})
    set(function_name ${CMAKE_MATCH_2})
    set(embed_header ${gen_dir}/${target}_idl_files.hpp)
    set(embed_source ${CMAKE_CURRENT_BINARY_DIR}/${target}_idl_files.cpp)
    file(CONFIGURE OUTPUT ${embed_header} @ONLY CONTENT
"// Generated by singularis_add_idl_types(${target}). Do not edit.
#pragma once

#include \"singularis/msg/idl_text.hpp\"

namespace @function_ns@ {

// The IDL files of ${target}, verbatim.
::singularis::msg::IdlFiles @function_name@();

}  // namespace @function_ns@
")
    file(CONFIGURE OUTPUT ${embed_source} @ONLY CONTENT
"// Generated by singularis_add_idl_types(${target}) from its IDL files. Do not edit.
#include \"${target}_idl_files.hpp\"

namespace @function_ns@ {
namespace {

const ::singularis::msg::IdlFile kFiles[] = {
@table@};

}  // namespace

::singularis::msg::IdlFiles @function_name@() { return {kFiles, sizeof(kFiles) / sizeof(kFiles[0])}; }

}  // namespace @function_ns@
")
    list(APPEND sources ${embed_source})
  endif()

  add_library(${target} SHARED ${sources})
  # Installed (singularis_install_idl_types), the headers go to <prefix>/include/<HEADER_PREFIX>.
  target_include_directories(${target} PUBLIC $<BUILD_INTERFACE:${gen_root}> $<BUILD_INTERFACE:${gen_dir}>
                                              $<INSTALL_INTERFACE:include> $<INSTALL_INTERFACE:include/${arg_HEADER_PREFIX}>)
  set_target_properties(${target} PROPERTIES SINGULARIS_GENERATED_ROOT ${gen_root})
  target_link_libraries(${target} PUBLIC ${arg_LINK} fastrtps fastcdr)
  target_compile_features(${target} PUBLIC cxx_std_17)
  # eProsima's generated code, not ours: no warnings. The embedded table is ours.
  set(generated ${sources})
  if(arg_EMBED_FUNCTION)
    list(REMOVE_ITEM generated ${embed_source})
  endif()
  set_source_files_properties(${generated} PROPERTIES COMPILE_OPTIONS "-w")
endfunction()

# singularis_install_idl_types(<target> [EXPORT <export-set>]): installs a types library built by
# singularis_add_idl_types, its generated headers under <prefix>/include and its library under
# <prefix>/lib.
function(singularis_install_idl_types target)
  cmake_parse_arguments(PARSE_ARGV 1 arg "" "EXPORT" "")
  get_target_property(gen_root ${target} SINGULARIS_GENERATED_ROOT)
  if(arg_EXPORT)
    install(TARGETS ${target} EXPORT ${arg_EXPORT} LIBRARY DESTINATION lib)
  else()
    install(TARGETS ${target} LIBRARY DESTINATION lib)
  endif()
  install(DIRECTORY ${gen_root}/ DESTINATION include FILES_MATCHING PATTERN "*.h" PATTERN "*.hpp")
endfunction()
