# Pure model library: Eigen, urdfdom, tinyxml2. No DDS, no ODE (the build enforces it: this
# target links nothing else).
add_library(singularis_model
  src/model.cpp
  src/physical_sanity.cpp
  src/dynamics.cpp
  src/singularity.cpp
  src/sensors.cpp
  src/data_directory.cpp
)
add_library(singularis::model ALIAS singularis_model)
target_include_directories(singularis_model PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(singularis_model
  PUBLIC Eigen3::Eigen
  PRIVATE urdfdom::urdfdom_model tinyxml2::tinyxml2 console_bridge::console_bridge)
target_compile_options(singularis_model PRIVATE -O3)
# Lets tests forbid heap use (Eigen::internal::set_is_malloc_allowed(false)) around any call.
target_compile_definitions(singularis_model PUBLIC EIGEN_RUNTIME_NO_MALLOC)
