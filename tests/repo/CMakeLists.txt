# Checks of the tree itself: the rules of docs/architecture.md that a grep can enforce.
add_test(NAME repo.no_fast_dds_include_outside_the_runtime
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/no_dds_outside_runtime.sh ${PROJECT_SOURCE_DIR})
