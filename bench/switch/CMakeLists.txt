# The controller-switch soak as a benchmark (realtime by default; figures in docs/switching.md).
add_executable(bench_switch bench_switch.cpp)
target_include_directories(bench_switch PRIVATE ${PROJECT_SOURCE_DIR}/tests/switch)
target_link_libraries(bench_switch PRIVATE singularis::framework nlohmann_json::nlohmann_json)
target_compile_definitions(bench_switch PRIVATE
  BENCH_DEPLOY_DIR="${PROJECT_SOURCE_DIR}/deploy"
  BENCH_SINGULARIS="$<TARGET_FILE:singularis>")
add_dependencies(bench_switch singularis singularis_components)
