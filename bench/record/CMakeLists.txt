# Recorder throughput against a raw write of the same bytes (issue 7).
add_executable(bench_record bench_record.cpp)
target_link_libraries(bench_record PRIVATE singularis::record singularis::robot_msgs)
