# IDL schemas and dynamic CDR. sbnav_recorder_schema: the OMG IDL parser and the CDR <-> JSON codec, no
# generated types. sbnav_idl_embed: the build tool that embeds sbnav's IDL files (run by
# idl/CMakeLists.txt). sbnav_recorder_schema_builtin: those embedded texts, sbnav::recorder::schema::builtin_idl().
add_library(sbnav_recorder_schema src/idl_lexer.cpp src/idl_parser.cpp src/idl_types.cpp
            src/idl_const_expr.cpp src/registry.cpp src/cdr_decode.cpp
            src/cdr_encode.cpp src/utf8.cpp src/upgrade.cpp)
target_include_directories(sbnav_recorder_schema PUBLIC include)
target_link_libraries(sbnav_recorder_schema PUBLIC nlohmann_json::nlohmann_json PRIVATE sbnav_warnings)
set_target_properties(sbnav_recorder_schema PROPERTIES POSITION_INDEPENDENT_CODE ON)

add_executable(sbnav_idl_embed tools/idl_embed.cpp)
target_link_libraries(sbnav_idl_embed PRIVATE sbnav_recorder_schema sbnav_warnings)
set_target_properties(sbnav_idl_embed PROPERTIES RUNTIME_OUTPUT_DIRECTORY
                      ${CMAKE_CURRENT_BINARY_DIR})

get_target_property(sbnav_builtin_idl_cpp sbnav_builtin_idl SBNAV_OUTPUT)
add_library(sbnav_recorder_schema_builtin ${sbnav_builtin_idl_cpp} src/builtin_lookup.cpp)
add_dependencies(sbnav_recorder_schema_builtin sbnav_builtin_idl)
target_link_libraries(sbnav_recorder_schema_builtin PUBLIC sbnav_recorder_schema PRIVATE sbnav_warnings)
set_target_properties(sbnav_recorder_schema_builtin PROPERTIES POSITION_INDEPENDENT_CODE ON)

sbnav_add_fuzzer(NAME cdr_decode SOURCES fuzz/fuzz_cdr_decode.cpp LIBS sbnav_recorder_schema_builtin
                 CORPUS ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/corpus/cdr_decode)
sbnav_add_fuzzer(NAME omgidl_parse SOURCES fuzz/fuzz_omgidl_parse.cpp LIBS sbnav_recorder_schema
                 CORPUS ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/corpus/omgidl_parse)
