# The renderer: paper-style trajectory and error images from plain structs (no bags, no DDS).
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs)

add_library(sbnav_render
  src/canvas.cpp
  src/canvas_lines.cpp
  src/canvas_axes.cpp
  src/canvas_legend.cpp
  src/scene.cpp
  src/map_plot.cpp
  src/map_marks.cpp
  src/map_layout.cpp
  src/map_legend.cpp
  src/map_inset.cpp
  src/errors_plot.cpp
  src/states_plot.cpp
  src/study_plots.cpp
  src/render.cpp)
target_include_directories(sbnav_render PUBLIC include)
target_include_directories(sbnav_render SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
target_link_libraries(sbnav_render PRIVATE opencv_core opencv_imgproc opencv_imgcodecs
                      sbnav_warnings)

# Any scene a decoder can produce (NaN, infinities, INT64 stamps, long names) draws without a
# crash: replayed by CTest as fuzz.render.corpus (the scene builder and the layouts, cheap) and
# fuzz.render_pixels.corpus (drawn), fuzzed with scripts/fuzz.sh render / render_pixels.
sbnav_add_fuzzer(NAME render SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/fuzz_render.cpp
                 LIBS sbnav_render CORPUS ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/corpus)
# The same inputs drawn to the last pixel: about 25 inputs/s under the sanitizers, so it runs
# for time, not to 10^7 (BENCHMARKS.md, fuzzing).
sbnav_add_fuzzer(NAME render_pixels SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/fuzz_render_pixels.cpp
                 LIBS sbnav_render CORPUS ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/corpus)
