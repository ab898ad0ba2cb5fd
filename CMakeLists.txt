cmake_minimum_required(VERSION 3.22)
project(singularis VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
set(CMAKE_LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/lib)
set(CMAKE_ARCHIVE_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/lib)
# Installed, every binary finds the project's libraries relative to itself (bin/ and lib/ under one
# prefix): the tree can be moved.
set(CMAKE_INSTALL_RPATH "$ORIGIN/../lib")

option(SINGULARIS_BUILD_TESTS "Build the tests" ON)
option(SINGULARIS_BUILD_BENCHMARKS "Build the benchmarks" ON)

add_compile_options(-Wall -Wextra -Wpedantic)

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(urdfdom REQUIRED)
find_package(tinyxml2 REQUIRED)
find_package(console_bridge REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(ODE REQUIRED IMPORTED_TARGET ode)

# Where the shipped data (robots, scenarios, deployments) lives in the source tree (for tests and
# benchmarks only). Programs find it at run time as share/singularis beside their bin/ or lib/
# (singularis::dataDirectory()); in the build tree that is a link to the source tree's deploy/.
set(SINGULARIS_DATA_DIR ${PROJECT_SOURCE_DIR})
file(MAKE_DIRECTORY ${PROJECT_BINARY_DIR}/share/singularis)
file(CREATE_LINK ${PROJECT_SOURCE_DIR}/deploy ${PROJECT_BINARY_DIR}/share/singularis/deploy SYMBOLIC)
# The framework's IDL files (Common.idl, ...), for a types library whose IDL includes them; and
# singularis_add_idl_types, the function that builds a types library (the framework's and a plugin's).
set(SINGULARIS_IDL_DIR ${PROJECT_SOURCE_DIR}/idl)
include(idl/SingularisIdl.cmake)
# singularis_plugin_manifest, singularis_install_plugin: the build writes each plugin's manifest.
include(components/framework/SingularisPlugin.cmake)

add_subdirectory(components/model)
add_subdirectory(components/mcap)
add_subdirectory(components/control)
add_subdirectory(plant)
add_subdirectory(components/sim)
add_subdirectory(idl)
add_subdirectory(components/framework)
add_subdirectory(components/robot)
add_subdirectory(components/record)
add_subdirectory(components/cdr)
add_subdirectory(components/websocket)
add_subdirectory(components/bridge)
add_subdirectory(tools/singularis)

include(tools/cmake/install.cmake)

if(SINGULARIS_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()
if(SINGULARIS_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
  add_subdirectory(bench)
endif()
