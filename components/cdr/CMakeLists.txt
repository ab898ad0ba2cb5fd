# Decoding and encoding CDR samples from their omgidl schema text (singularis topic echo, topic pub)
# and the size bound of a type; no DDS.
add_library(singularis_cdr STATIC src/tokenize.cpp src/parse.cpp src/decode.cpp src/encode.cpp src/size.cpp)
add_library(singularis::cdr ALIAS singularis_cdr)
target_include_directories(singularis_cdr PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(singularis_cdr PUBLIC nlohmann_json::nlohmann_json)
