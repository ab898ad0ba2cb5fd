# Pure control library: trajectories, singular-region detection, the operational-space laws,
# the exit re-planner, scenarios and metrics. Eigen, tinyxml2, nlohmann_json only: no DDS, no ODE.
add_library(singularis_control
  src/trajectory.cpp
  src/state.cpp
  src/regions.cpp
  src/controller.cpp
  src/friction.cpp
  src/joint_observer.cpp
  src/generator.cpp
  src/metrics.cpp
  src/torque_steps.cpp
  src/scenario.cpp
  src/path_check.cpp
  src/families.cpp
  src/singularity_type.cpp
)
add_library(singularis::control ALIAS singularis_control)
target_include_directories(singularis_control PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(singularis_control PUBLIC singularis::model PRIVATE tinyxml2::tinyxml2 nlohmann_json::nlohmann_json)
target_compile_options(singularis_control PRIVATE -O3)
