add_executable(singularis main.cpp args.cpp model_command.cpp plant_command.cpp sim_command.cpp validate_command.cpp deploy_command.cpp report.cpp)
target_include_directories(singularis PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(singularis PRIVATE singularis::model singularis::plant singularis::sim singularis::framework nlohmann_json::nlohmann_json)
