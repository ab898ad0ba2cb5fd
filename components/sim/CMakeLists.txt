# The direct-call simulation loop (control library + ODE plant) and the held-out benchmark that
# runs it in parallel over scenario families, used by `singularis sim`.
find_package(Threads REQUIRED)
add_library(singularis_sim src/simulation.cpp src/benchmark.cpp)
add_library(singularis::sim ALIAS singularis_sim)
target_include_directories(singularis_sim PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(singularis_sim PUBLIC singularis::control singularis::plant PRIVATE nlohmann_json::nlohmann_json Threads::Threads)
target_compile_options(singularis_sim PRIVATE -O3)
