# The shipped robot components (kinematics, region_detector, osc_controller, trajectory, ode_plant, metrics):
# thin adapters over the pure libraries, in one plugin that the framework loads by name
# (<plugin library="singularis_components"/>).

# The application's topic types (idl/): the shared library singularis_robot_msgs, built by the
# same function as the framework's types; the plugin registers them. Kept with the plugin that
# owns them, as an out-of-tree plugin keeps its own; the tools and tests that read them link it.
singularis_add_idl_types(singularis_robot_msgs
  FILES idl/JointState.idl idl/JointTorqueCommand.idl idl/ModelState.idl idl/RegionState.idl
        idl/TaskReference.idl idl/CommandAudit.idl
  INCLUDE_DIRS ${SINGULARIS_IDL_DIR}
  HEADER_PREFIX singularis/msg
  EMBED_FUNCTION singularis::robot_msgs::idlFiles
  LINK singularis::idl)
add_library(singularis::robot_msgs ALIAS singularis_robot_msgs)
target_sources(singularis_robot_msgs PRIVATE idl/topic_types.cpp)
target_include_directories(singularis_robot_msgs PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/idl/include>
                                                        $<INSTALL_INTERFACE:include>)
set_target_properties(singularis_robot_msgs PROPERTIES EXPORT_NAME robot_msgs)
target_link_libraries(singularis_robot_msgs PUBLIC singularis::framework)

add_library(singularis_components MODULE
  src/robot_component.cpp
  src/kinematics.cpp
  src/region_detector.cpp
  src/osc_controller.cpp
  src/trajectory.cpp
  src/ode_plant.cpp
  src/metrics.cpp
  src/plugin.cpp
)
target_include_directories(singularis_components PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(singularis_components PRIVATE singularis::framework singularis::control singularis::plant singularis::sim singularis::robot_common)
set_target_properties(singularis_components PROPERTIES
  LIBRARY_OUTPUT_DIRECTORY ${CMAKE_LIBRARY_OUTPUT_DIRECTORY}
  CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON)
singularis_plugin_manifest(singularis_components)

# What the robot components share with the tools (singularis analyze): header-only.
add_library(singularis_robot_common INTERFACE)
add_library(singularis::robot_common ALIAS singularis_robot_common)
target_include_directories(singularis_robot_common INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(singularis_robot_common INTERFACE singularis::control singularis::model singularis::robot_msgs)
