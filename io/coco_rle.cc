#include "io/coco_rle.h"

#include <algorithm>
#include <cstddef>

namespace sgcal {

MaskRle EncodeMaskRle(const std::vector<std::uint8_t>& labels, int width, int height, std::uint8_t label) {
  MaskRle rle;
  rle.width = width;
  rle.height = height;
  rle.x0 = width;
  rle.y0 = height;
  bool current = false;
  std::uint32_t run = 0;
  for (int x = 0; x < width; ++x) {
    for (int y = 0; y < height; ++y) {
      const bool set = labels[static_cast<size_t>(y) * static_cast<size_t>(width) + static_cast<size_t>(x)] == label;
      if (set != current) {
        rle.counts.push_back(run);
        run = 0;
        current = set;
      }
      ++run;
      if (set) {
        ++rle.area;
        rle.x0 = std::min(rle.x0, x);
        rle.y0 = std::min(rle.y0, y);
        rle.x1 = std::max(rle.x1, x);
        rle.y1 = std::max(rle.y1, y);
      }
    }
  }
  rle.counts.push_back(run);
  return rle;
}

}  // namespace sgcal
