# Benchmarks of the component framework against raw Fast DDS and against the machine's floor:
#   bench_hop       one topic hop (JointState), framework components vs a raw DataWriter/DataReader
#                   pair with the same profiles, interleaved in one run (Google Benchmark)
#   bench_realtime  the robot graph in realtime mode at 1 kHz vs a bare clock_nanosleep loop (a plain
#                   program: its run lasts --seconds, 60 by default)
set(bench_profiles_dir ${SINGULARIS_DATA_DIR}/deploy/profiles)

add_executable(bench_hop bench_hop.cpp)
target_link_libraries(bench_hop PRIVATE singularis_framework singularis::robot_msgs benchmark::benchmark)
target_compile_definitions(bench_hop PRIVATE BENCH_PROFILES_DIR="${bench_profiles_dir}")

add_executable(bench_realtime bench_realtime.cpp)
target_link_libraries(bench_realtime PRIVATE singularis_framework singularis::robot_msgs)
target_compile_definitions(bench_realtime PRIVATE
  BENCH_PROFILES_DIR="${bench_profiles_dir}"
  BENCH_DATA_DIR="${SINGULARIS_DATA_DIR}"
  BENCH_PLUGIN_DIR="$<TARGET_FILE_DIR:singularis_components>")
# The robot components are a plugin loaded by name at run time: build it with the benchmark.
add_dependencies(bench_realtime singularis_components)
