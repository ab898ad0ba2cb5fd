# Recording and replaying DDS traffic: the raw sample type, the MCAP recorder and the replayer
# (behind singularis record, replay, analyze and deploy --record).
find_package(fastrtps REQUIRED)
add_library(singularis_record STATIC src/raw_type.cpp src/raw_reader.cpp src/recorder.cpp src/replayer.cpp src/type_catalog.cpp)
add_library(singularis::record ALIAS singularis_record)
target_include_directories(singularis_record PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(singularis_record PUBLIC singularis::mcap singularis::framework fastrtps PRIVATE singularis_cdr)

# What the recorder writes beside the DDS samples (the robot's Foxglove channels) and what
# singularis info reads back from a file: pure, no DDS (the MCAP and model libraries only).
add_library(singularis_record_files STATIC src/foxglove.cpp src/recording_info.cpp)
add_library(singularis::record_files ALIAS singularis_record_files)
target_include_directories(singularis_record_files PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(singularis_record_files PUBLIC singularis::mcap singularis::model)
