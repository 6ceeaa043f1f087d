# Fuzz targets. Every parser of outside bytes gets one: fuzz/<name>.cpp style sources that
# define LLVMFuzzerTestOneInput, and a seed corpus folder in the repository.
#
#   sbnav_add_fuzzer(NAME evologics SOURCES fuzz_evologics.cpp LIBS sbnav_evologics
#                    CORPUS ${CMAKE_CURRENT_SOURCE_DIR}/corpus/evologics)
#
# Normal build (g++ or clang, SBNAV_FUZZ=OFF): the target links fuzz/replay_main.cpp, which
# runs LLVMFuzzerTestOneInput once on every corpus file, and CTest runs it as
# `fuzz.<name>.corpus` (label fuzz) so CI replays every corpus on every change.
# Fuzz build (clang, -DSBNAV_FUZZ=ON, see scripts/fuzz.sh): the whole tree is compiled with
# -fsanitize=fuzzer-no-link,address,undefined and the targets link libFuzzer's own main.
option(SBNAV_FUZZ "Build libFuzzer targets (clang only)" OFF)
if(SBNAV_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "SBNAV_FUZZ needs clang (CXX=clang++)")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer -g)
  add_link_options(-fsanitize=address,undefined)
endif()

function(sbnav_add_fuzzer)
  cmake_parse_arguments(F "" "NAME;CORPUS" "SOURCES;LIBS" ${ARGN})
  if(NOT F_NAME OR NOT F_SOURCES OR NOT F_CORPUS)
    message(FATAL_ERROR "sbnav_add_fuzzer needs NAME, SOURCES and CORPUS")
  endif()
  set(target sbnav_fuzz_${F_NAME})
  if(SBNAV_FUZZ)
    add_executable(${target} ${F_SOURCES})
    target_link_options(${target} PRIVATE -fsanitize=fuzzer)
  else()
    add_executable(${target} ${F_SOURCES} ${PROJECT_SOURCE_DIR}/fuzz/replay_main.cpp)
  endif()
  target_link_libraries(${target} PRIVATE ${F_LIBS} sbnav_warnings)
  set_property(GLOBAL APPEND PROPERTY SBNAV_FUZZERS "${F_NAME}=${F_CORPUS}")
  if(SBNAV_BUILD_TESTS AND NOT SBNAV_FUZZ)
    add_test(NAME fuzz.${F_NAME}.corpus COMMAND ${target} ${F_CORPUS})
    set_tests_properties(fuzz.${F_NAME}.corpus PROPERTIES LABELS fuzz)
  endif()
endfunction()
