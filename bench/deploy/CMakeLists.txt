# Lockstep throughput of the shipped deployments against the direct-call loop (issue 5).
add_executable(bench_lockstep bench_lockstep.cpp)
target_link_libraries(bench_lockstep PRIVATE singularis::framework singularis::sim singularis::control benchmark::benchmark)
target_compile_definitions(bench_lockstep PRIVATE
  SINGULARIS_BENCH_DATA_DIR="${SINGULARIS_DATA_DIR}"
  SINGULARIS_BENCH_EXE="$<TARGET_FILE:singularis>")
add_dependencies(bench_lockstep singularis singularis_components)
