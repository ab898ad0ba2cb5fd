# The ODE plant: a simulation of the arm built from the same Model the controllers use.
# The only target of the project that links ODE (the model library stays middleware- and
# engine-free).
add_library(singularis_plant src/plant.cpp src/safety.cpp)
add_library(singularis::plant ALIAS singularis_plant)
target_include_directories(singularis_plant PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(singularis_plant PUBLIC singularis::model PRIVATE PkgConfig::ODE)
target_compile_options(singularis_plant PRIVATE -O3)
