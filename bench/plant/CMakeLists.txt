# Plant benchmark: time per step of the full arm and its real-time factor, against peers.
add_executable(bench_plant bench_plant.cpp)
target_link_libraries(bench_plant PRIVATE singularis::plant singularis::model benchmark::benchmark PkgConfig::ODE)
target_compile_options(bench_plant PRIVATE -O3)
