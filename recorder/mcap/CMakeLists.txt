find_package(PkgConfig REQUIRED)
pkg_check_modules(ZSTD REQUIRED IMPORTED_TARGET libzstd)
pkg_check_modules(LZ4 REQUIRED IMPORTED_TARGET liblz4)
find_package(ZLIB REQUIRED)

# MCAP writer, reader, bag info and recover (no DDS).
add_library(sbnav_recorder_mcap STATIC
  src/records.cpp
  src/io.cpp
  src/compression.cpp
  src/file_writer.cpp
  src/writer.cpp
  src/reader.cpp
  src/reader_open.cpp
  src/reader_scan.cpp
  src/reader_chunks.cpp
  src/info.cpp
  src/recover.cpp)
target_include_directories(sbnav_recorder_mcap PUBLIC include)
target_link_libraries(sbnav_recorder_mcap
  PUBLIC sbnav_recorder_storage nlohmann_json::nlohmann_json
  PRIVATE PkgConfig::ZSTD PkgConfig::LZ4 ZLIB::ZLIB sbnav_warnings)
target_link_libraries(sbnav_recorder_mcap PRIVATE sbnav_version)

# Reader and recover on arbitrary bytes.
sbnav_add_fuzzer(NAME mcap_reader SOURCES fuzz/fuzz_mcap_reader.cpp LIBS sbnav_recorder_mcap
                 CORPUS ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/corpus)
