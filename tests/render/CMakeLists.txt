# The renderer: unit and image tests (GoogleTest), a sample-image writer and a benchmark.
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs)

add_executable(sbnav_render_samples render_samples.cpp)
target_link_libraries(sbnav_render_samples PRIVATE sbnav_render sbnav_common sbnav_warnings)

# Unit and image tests; the golden images are in tests/data/render (SBNAV_UPDATE_GOLDEN=1
# rewrites them). The internals (ticks, decimation) are tested through render/src.
add_executable(sbnav_render_tests test_render.cpp test_states_plot.cpp test_render_bound.cpp)
target_include_directories(sbnav_render_tests PRIVATE ${PROJECT_SOURCE_DIR}/render/src)
target_include_directories(sbnav_render_tests SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
target_link_libraries(sbnav_render_tests PRIVATE sbnav_render sbnav_common opencv_core
                      opencv_imgproc opencv_imgcodecs GTest::gtest_main sbnav_warnings)
target_compile_definitions(sbnav_render_tests PRIVATE SBNAV_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
gtest_discover_tests(sbnav_render_tests TEST_PREFIX "render." DISCOVERY_TIMEOUT 60
                     PROPERTIES LABELS render)

# Render time of a 6-hour scene: ./build/bin/sbnav_render_bench (Google Benchmark).
find_package(benchmark QUIET)
if(benchmark_FOUND)
  add_executable(sbnav_render_bench bench_render.cpp)
  target_link_libraries(sbnav_render_bench PRIVATE sbnav_render sbnav_common benchmark::benchmark
                        sbnav_warnings)
endif()
