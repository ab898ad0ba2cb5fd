# The live bridge (singularis bridge): DDS topics to Foxglove WebSocket clients, the samples'
# bytes as the recorder stores them, the robot's derived channels, and the web view over HTTP.
find_package(fastrtps REQUIRED)
find_package(Threads REQUIRED)
add_library(singularis_bridge STATIC src/bridge.cpp src/switch_worker.cpp src/web_files.cpp)
add_library(singularis::bridge ALIAS singularis_bridge)
target_include_directories(singularis_bridge PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(singularis_bridge PUBLIC singularis::record singularis::record_files singularis::websocket
                                               singularis::framework fastrtps
                                        PRIVATE nlohmann_json::nlohmann_json Threads::Threads)

add_subdirectory(web)
