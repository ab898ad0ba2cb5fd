# The framework's own topic types.
#
# Common (CycleStamp and the shared constants), ComponentStatus, ControllerSwitch (switch and load
# requests and replies), ProcessState and TypeDescription (the types a deployment advertises), compiled by fastddsgen at build time (never committed)
# by singularis_add_idl_types (SingularisIdl.cmake, the function a plugin uses for its own types)
# into the shared library singularis_idl (singularis::idl), included as
# <singularis/msg/ComponentStatus.h> and so on. The IDL text of every file is embedded too
# (singularis::msg::frameworkIdlFiles), so that a program can describe each type at run time and
# a plugin's IDL can #include "Common.idl" (SINGULARIS_IDL_DIR, set by the top-level CMakeLists).
# The robot application's types are the robot plugin's (components/robot/idl).
singularis_add_idl_types(singularis_idl
  FILES Common.idl ComponentStatus.idl ControllerSwitch.idl ProcessState.idl TypeDescription.idl
  HEADER_PREFIX singularis/msg
  EMBED_FUNCTION singularis::msg::detail::frameworkIdlFiles)
target_sources(singularis_idl PRIVATE src/idl_text.cpp)
add_library(singularis::idl ALIAS singularis_idl)
target_include_directories(singularis_idl PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
                                                 $<INSTALL_INTERFACE:include>)
set_target_properties(singularis_idl PROPERTIES EXPORT_NAME idl)
