// Fuzz target: a scene decoded from bytes (fuzz_input.hpp) through the renderer's scene builder
// (cleaning, statistics, decimation) and the maps' layouts, without the pixel work
// (render::lay_out_scene): cheap enough for 10^7 runs. fuzz_render_pixels.cpp draws the same
// inputs. The oracle: no crash, no RenderError (the options are valid), and layouts that make
// sense: every map fits its image with a finite, positive scale, and pixel-free images.
#include <cmath>

#include "fuzz_input.hpp"

namespace {

bool inside(const sbnav::render::PixelRect& r, int w, int h) {
  return r.x >= 0 && r.y >= 0 && r.width >= 0 && r.height >= 0 && r.x + r.width <= w &&
         r.y + r.height <= h;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const auto in = sbnav::render::fuzz::decode(data, size);
  const sbnav::render::Drawing d = sbnav::render::lay_out_scene(in.scene, in.opt);
  for (const auto& im : d.images) {
    if (!im.bgr.empty() || im.info.width_px != in.opt.width_px ||
        im.info.height_px != in.opt.height_px || !im.info.map) {
      __builtin_trap();
    }
    const auto& t = *im.info.map;
    if (!(std::isfinite(t.px_per_m) && t.px_per_m > 0.0) || !inside(t.plot, im.info.width_px, im.info.height_px)) {
      __builtin_trap();
    }
  }
  if (d.stats.size() > 64) __builtin_trap();  // at most 2 vehicles of 12 series
  return 0;
}
