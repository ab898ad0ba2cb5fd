# Benchmarks. Built by the normal build when SINGULARIS_BUILD_BENCHMARKS is ON (the top level
# finds Google Benchmark before adding this directory).

# Orocos KDL is the reference the model benchmark is compared against. It is a benchmark-only
# dependency: it is linked to bench_model and to nothing else. Debian's config file exports
# variables (orocos_kdl_INCLUDE_DIRS, orocos_kdl_LIBRARIES = orocos-kdl), not an imported target.
find_package(orocos_kdl REQUIRED)

add_executable(bench_model bench_model.cpp)
target_include_directories(bench_model SYSTEM PRIVATE ${orocos_kdl_INCLUDE_DIRS})
target_link_libraries(bench_model PRIVATE
  singularis::model
  benchmark::benchmark
  ${orocos_kdl_LIBRARIES})
target_compile_options(bench_model PRIVATE -O3)

if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/plant/CMakeLists.txt)
  add_subdirectory(plant)
endif()

add_subdirectory(framework)
add_subdirectory(deploy)
add_subdirectory(record)
add_subdirectory(switch)
