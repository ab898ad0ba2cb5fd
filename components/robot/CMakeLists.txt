# The shipped robot components (kinematics, region_detector, osc_controller, trajectory, ode_plant, metrics):
# thin adapters over the pure libraries, in one plugin that the framework loads by name
# (<plugin library="singularis_components"/>).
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

# What the robot components share with the tools (singularis analyze): header-only.
add_library(singularis_robot_common INTERFACE)
add_library(singularis::robot_common ALIAS singularis_robot_common)
target_include_directories(singularis_robot_common INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(singularis_robot_common INTERFACE singularis::control singularis::model singularis_idl)
