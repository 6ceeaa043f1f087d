# Fails when a source file outside tests/ is longer than MAX_LINES lines, and names each one.
# Run as a test: cmake -DSOURCE_DIR=<repo> [-DMAX_LINES=600] -P CheckSourceLength.cmake
# The files are the .cpp/.hpp/.h/.cc that git tracks or would add (without git: every such file
# under SOURCE_DIR outside build*/ and hidden folders). Generated code lives in the build tree
# and is never tracked; fuzz corpora and test data are not source.
cmake_minimum_required(VERSION 3.22)
if(NOT DEFINED SOURCE_DIR)
  message(FATAL_ERROR "CheckSourceLength: SOURCE_DIR is not set")
endif()
if(NOT DEFINED MAX_LINES)
  set(MAX_LINES 600)
endif()

find_package(Git QUIET)
set(files "")
if(GIT_FOUND)
  execute_process(COMMAND ${GIT_EXECUTABLE} ls-files --cached --others --exclude-standard -- *.cpp *.hpp *.h *.cc
                  WORKING_DIRECTORY ${SOURCE_DIR} RESULT_VARIABLE rc OUTPUT_VARIABLE out
                  ERROR_QUIET)
  if(rc EQUAL 0)
    string(REPLACE "\n" ";" files "${out}")
  endif()
endif()
if(files STREQUAL "")
  file(GLOB_RECURSE files RELATIVE ${SOURCE_DIR} ${SOURCE_DIR}/*.cpp ${SOURCE_DIR}/*.hpp
       ${SOURCE_DIR}/*.h ${SOURCE_DIR}/*.cc)
  list(FILTER files EXCLUDE REGEX "^(build[^/]*|\\.[^/]*)/")
endif()
list(FILTER files EXCLUDE REGEX "^tests/")
list(FILTER files EXCLUDE REGEX "(^|/)corpus/")
list(FILTER files EXCLUDE REGEX "^$")

set(over "")
set(checked 0)
foreach(f IN LISTS files)
  if(NOT EXISTS ${SOURCE_DIR}/${f})
    continue()  # deleted in the work tree, not yet in the index
  endif()
  file(READ ${SOURCE_DIR}/${f} text)
  string(REGEX MATCHALL "\n" newlines "${text}")
  list(LENGTH newlines n)
  math(EXPR checked "${checked} + 1")
  if(n GREATER MAX_LINES)
    list(APPEND over "${n} ${f}")
  endif()
endforeach()

if(over)
  list(SORT over COMPARE NATURAL ORDER DESCENDING)
  list(LENGTH over count)
  message("${count} source file(s) outside tests/ longer than ${MAX_LINES} lines "
          "(split them along their seams):")
  foreach(line IN LISTS over)
    message("  ${line}")
  endforeach()
  message(FATAL_ERROR "source files over ${MAX_LINES} lines")
endif()
message("${checked} source files outside tests/, none longer than ${MAX_LINES} lines")
