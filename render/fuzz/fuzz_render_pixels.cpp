// Fuzz target: a scene decoded from bytes (fuzz_input.hpp), drawn in memory, every pixel. Any
// input must give images and warnings, never a crash. The slow one (the drawing is most of an
// input's time); fuzz_render.cpp runs the same inputs through the layout alone.
#include "fuzz_input.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const auto in = sbnav::render::fuzz::decode(data, size);
  // A RenderError here is a bug too: the options are valid.
  const sbnav::render::Drawing d = sbnav::render::draw_scene(in.scene, in.opt);
  for (const auto& im : d.images) {
    if (im.bgr.size() != static_cast<std::size_t>(im.info.width_px) * im.info.height_px * 3) {
      __builtin_trap();
    }
  }
  return 0;
}
