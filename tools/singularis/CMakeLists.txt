find_package(CLI11 REQUIRED)
find_package(yaml-cpp REQUIRED)  # topic pub's VALUE (Debian's libyaml-cpp-dev)
add_executable(singularis main.cpp args.cpp verbs.cpp help.cpp model_command.cpp plant_command.cpp sim_command.cpp validate_command.cpp deploy_command.cpp report.cpp record_command.cpp replay_command.cpp analyze_command.cpp recording.cpp)
target_sources(singularis PRIVATE switch_command.cpp security_command.cpp middleware_fault.cpp plugins.cpp describe_command.cpp
                                  topic_command.cpp topic_discovery.cpp topic_echo.cpp controllers_command.cpp bridge_command.cpp
                                  robot_channels.cpp info_command.cpp progress.cpp stop_signals.cpp output_path.cpp
                                  topic_info.cpp topic_pub.cpp param_command.cpp completion_names.cpp)
target_include_directories(singularis PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_definitions(singularis PRIVATE SINGULARIS_VERSION="${PROJECT_VERSION}")
target_link_libraries(singularis PRIVATE singularis::model singularis::plant singularis::sim singularis::framework singularis::record singularis::record_files singularis::cdr singularis::bridge singularis::robot_common singularis::robot_msgs nlohmann_json::nlohmann_json CLI11::CLI11 yaml-cpp)
