# Pure MCAP read/write library (spec v0): no DDS and no ODE. Needs liblz4 (frame API) and
# libzstd for chunk compression, zlib for the CRC-32 of chunks, data section and summary.
pkg_check_modules(SINGULARIS_LZ4 REQUIRED IMPORTED_TARGET GLOBAL liblz4)
pkg_check_modules(SINGULARIS_ZSTD REQUIRED IMPORTED_TARGET GLOBAL libzstd)
find_package(ZLIB REQUIRED)

add_library(singularis_mcap STATIC
  src/types.cpp
  src/crc32.cpp
  src/compression.cpp
  src/writer.cpp
  src/reader.cpp
  src/reader_scan.cpp
  src/reader_walk.cpp
  src/reader_records.cpp
  src/recover.cpp
)
add_library(singularis::mcap ALIAS singularis_mcap)
target_include_directories(singularis_mcap PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(singularis_mcap PRIVATE PkgConfig::SINGULARIS_LZ4 PkgConfig::SINGULARIS_ZSTD ZLIB::ZLIB)
target_compile_options(singularis_mcap PRIVATE -O2)
