# The direct-call simulation loop (control library + ODE plant), used by `singularis sim`.
add_library(singularis_sim src/simulation.cpp)
add_library(singularis::sim ALIAS singularis_sim)
target_include_directories(singularis_sim PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(singularis_sim PUBLIC singularis::control singularis::plant)
target_compile_options(singularis_sim PRIVATE -O3)
